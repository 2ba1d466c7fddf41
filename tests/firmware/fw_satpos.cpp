// fw_satpos: satellite states from the *firmware* IS-GPS-200 implementation, for the
// independent checks against gnss_lib_py (tests/python/test_firmware.py, test_ephemeris.py).
//   fw_satpos SCENARIO T0 T1 DT OUT   rows: prn, week, tow, x, y, z, vx, vy, vz, clk, clk_rate
//   fw_satpos --ephemerides EPH TIMES OUT
//     EPH rows (23 doubles): prn, week, toe, toc, sqrt_a, e, i0, omega0, omega, m0, delta_n,
//       idot, omega_dot, cuc, cus, cic, cis, crc, crs, af0, af1, af2, tgd
//     TIMES rows (3 doubles): ephemeris row, week, tow
//     OUT rows (10 doubles): ephemeris row, x, y, z, vx, vy, vz, clk, clk_rate, check status
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fw_io.hpp"
#include "oscnav_sim/almanac.hpp"

namespace {
std::vector<double> read_doubles(const char* path, size_t cols) {
  FILE* in = std::fopen(path, "rb");
  if (!in) throw std::runtime_error(std::string("cannot open ") + path);
  std::vector<double> v;
  double d;
  while (std::fread(&d, sizeof d, 1, in) == 1) v.push_back(d);
  std::fclose(in);
  if (v.size() % cols) throw std::runtime_error(std::string("bad row size in ") + path);
  return v;
}

int ephemeris_mode(const char* eph_path, const char* times_path, const char* out_path) {
  const std::vector<double> eph = read_doubles(eph_path, 23), times = read_doubles(times_path, 3);
  FILE* out = std::fopen(out_path, "wb");
  if (!out) throw std::runtime_error("cannot open output");
  for (size_t k = 0; k < times.size(); k += 3) {
    const size_t r = static_cast<size_t>(times[k]);
    if (23 * (r + 1) > eph.size()) throw std::runtime_error("ephemeris row out of range");
    const double* v = &eph[23 * r];
    on_ephemeris e{};
    e.prn = static_cast<int32_t>(v[0]);
    e.week = static_cast<int32_t>(v[1]);
    e.toe = v[2];
    e.toc = v[3];
    e.sqrt_a = v[4];
    e.e = v[5];
    e.i0 = v[6];
    e.omega0 = v[7];
    e.omega = v[8];
    e.m0 = v[9];
    e.delta_n = v[10];
    e.idot = v[11];
    e.omega_dot = v[12];
    e.cuc = v[13];
    e.cus = v[14];
    e.cic = v[15];
    e.cis = v[16];
    e.crc = v[17];
    e.crs = v[18];
    e.af0 = v[19];
    e.af1 = v[20];
    e.af2 = v[21];
    e.tgd = v[22];
    on_sat_state s{};
    const on_status chk = on_ephemeris_check(&e);
    const on_status st = on_sat_state_at(&e, static_cast<int32_t>(times[k + 1]), times[k + 2], &s);
    const double row[10] = {static_cast<double>(r),
                            s.pos[0],
                            s.pos[1],
                            s.pos[2],
                            s.vel[0],
                            s.vel[1],
                            s.vel[2],
                            s.clock,
                            s.clock_rate,
                            static_cast<double>(st != ON_OK ? st : chk)};
    std::fwrite(row, sizeof(double), 10, out);
  }
  std::fclose(out);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "--ephemerides") {
    try {
      return ephemeris_mode(argv[2], argv[3], argv[4]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fw_satpos: error: %s\n", e.what());
      return 1;
    }
  }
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
