// fw_satpos: satellite states from the *firmware* IS-GPS-200 implementation, for the
// independent check against gnss_lib_py (tests/python/test_firmware.py).
//   fw_satpos SCENARIO T0 T1 DT OUT   rows: prn, week, tow, x, y, z, vx, vy, vz, clk, clk_rate
#include <cstdio>
#include <cstdlib>

#include "fw_io.hpp"
#include "oscnav_sim/almanac.hpp"

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: fw_satpos SCENARIO T0 T1 DT OUT\n");
    return 2;
  }
  try {
    const auto sc = oscnav::sim::load_scenario(argv[1]);
    const auto alm =
        oscnav::sim::load_yuma(sc.gps.almanac_path, sc.gps.gps_week, sc.gps.almanac_week);
    FILE* out = std::fopen(argv[5], "wb");
    if (!out) throw std::runtime_error("cannot open output");
    const double t0 = std::atof(argv[2]), t1 = std::atof(argv[3]), dt = std::atof(argv[4]);
    for (double t = t0; t <= t1 + 1e-9; t += dt) {
      const double tow = sc.gps.tow0_s + t;
      for (const auto& a : alm) {
        oscnav::gps_ephemeris_t m{};
        m.prn = a.prn;
        m.week = a.week;
        m.toe = a.toe;
        m.toc = a.toc;
        m.sqrt_a = a.sqrt_a;
        m.e = a.e;
        m.i0 = a.i0;
        m.omega0 = a.omega0;
        m.omega = a.omega;
        m.m0 = a.m0;
        m.omega_dot = a.omega_dot;
        m.af0 = a.af0;
        m.af1 = a.af1;
        const on_ephemeris e = oscnav::fwtest::to_ephemeris(m);
        if (on_ephemeris_check(&e) != ON_OK)
          throw std::runtime_error("almanac entry fails the firmware check");
        on_sat_state s;
        if (on_sat_state_at(&e, sc.gps.gps_week, tow, &s) != ON_OK)
          throw std::runtime_error("sat state failed");
        const double row[11] = {static_cast<double>(a.prn),
                                static_cast<double>(sc.gps.gps_week),
                                tow,
                                s.pos[0],
                                s.pos[1],
                                s.pos[2],
                                s.vel[0],
                                s.vel[1],
                                s.vel[2],
                                s.clock,
                                s.clock_rate};
        std::fwrite(row, sizeof(double), 11, out);
      }
    }
    std::fclose(out);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fw_satpos: error: %s\n", e.what());
    return 1;
  }
}
