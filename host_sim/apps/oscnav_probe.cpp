// oscnav_probe: dumps model outputs as raw little-endian float64 rows, for the Python
// model-validation tests (Allan deviation, PSD, satellite positions, measurement errors).
//   oscnav_probe oscillator   SCENARIO DT STEPS OUT   rows: t, 10 states, df_total
//   oscnav_probe osc-init     SCENARIO RUNS OUT       rows: 10 initial states, one per seed
//   oscnav_probe satellites   SCENARIO T0 T1 DT OUT   rows: prn, week, tow, x, y, z, vx, vy, vz,
//   clk_s, clk_rate oscnav_probe measurements SCENARIO DT DURATION OUT
//        rows: t, prn, elev, pr, prr, range, range_rate, c*dphi, c*mean_df, sv_clock_m,
//              iono, tropo, multipath_m, multipath_mps, noise_m, noise_mps, sv_clock_err_m,
//              c*sv_clock_rate, broadcast_range
// Exit codes: 0 ok, 2 bad arguments or scenario, 1 other error.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "oscnav_sim/almanac.hpp"
#include "oscnav_sim/constants.hpp"
#include "oscnav_sim/gnss_receiver.hpp"
#include "oscnav_sim/oscillator.hpp"
#include "oscnav_sim/scenario.hpp"

using namespace oscnav::sim;

namespace {

class RowWriter {
 public:
  explicit RowWriter(const char* path) : f_(std::fopen(path, "wb")) {
    if (!f_) throw std::runtime_error(std::string("cannot open output ") + path);
  }
  ~RowWriter() {
    if (f_) std::fclose(f_);
  }
  void row(const std::vector<double>& r) {
    if (std::fwrite(r.data(), sizeof(double), r.size(), f_) != r.size())
      throw std::runtime_error("short write");
  }

 private:
  FILE* f_;
};

double num(const char* s) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (*end != '\0') throw std::invalid_argument(std::string("not a number: ") + s);
  return v;
}

void osc_row(RowWriter& w, double t, const Oscillator& o) {
  std::vector<double> r{t};
  for (int i = 0; i < kOscStates; ++i) r.push_back(o.state()(i));
  r.push_back(o.freq_total());
  w.row(r);
}

int oscillator(const Scenario& sc, double dt, long steps, const char* out) {
  Oscillator osc(sc.oscillator, dt, Rng(sc.seed).fork(11));
  RowWriter w(out);
  osc_row(w, 0.0, osc);
  for (long k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    osc.step(t, 0.0, 0.0);
    osc_row(w, t + dt, osc);
  }
  return 0;
}

int osc_init(const Scenario& sc, long runs, const char* out) {
  RowWriter w(out);
  for (long i = 0; i < runs; ++i) {
    Oscillator osc(sc.oscillator, sc.step_s, Rng(sc.seed + static_cast<uint64_t>(i)).fork(11));
    std::vector<double> r;
    for (int j = 0; j < kOscStates; ++j) r.push_back(osc.state()(j));
    w.row(r);
  }
  return 0;
}

int satellites(const Scenario& sc, double t0, double t1, double dt, const char* out) {
  const auto eph = load_yuma(sc.gps.almanac_path, sc.gps.gps_week, sc.gps.almanac_week);
  RowWriter w(out);
  for (double t = t0; t <= t1 + 1e-9; t += dt) {
    int week = sc.gps.gps_week;
    double tow = sc.gps.tow0_s + t;
    while (tow >= kSecondsPerWeek) {
      tow -= kSecondsPerWeek;
      ++week;
    }
    for (const GpsEphemeris& e : eph) {
      const SatelliteState s = satellite_state(e, week, tow);
      w.row({static_cast<double>(e.prn), static_cast<double>(week), tow, s.pos.x(), s.pos.y(),
             s.pos.z(), s.vel.x(), s.vel.y(), s.vel.z(), s.clock_s, s.clock_rate});
    }
  }
  return 0;
}

int measurements(const Scenario& sc, double dt, double duration, const char* out) {
  // Static user at the scenario start, clock with the scenario's oscillator, errors per scenario.
  GnssReceiver rx(sc.gps, load_yuma(sc.gps.almanac_path, sc.gps.gps_week, sc.gps.almanac_week),
                  Rng(sc.seed).fork(14));
  Oscillator osc(sc.oscillator, dt, Rng(sc.seed).fork(11));
  const UserKinematics user{{sc.trajectory.lat0, sc.trajectory.lon0, sc.trajectory.h0},
                            Eigen::Vector3d::Zero()};
  RowWriter w(out);
  double prev_phase = osc.phase();
  for (double t = 0.0; t <= duration + 1e-9; t += dt) {
    const double mean_df = t > 0.0 ? (osc.phase() - prev_phase) / dt : osc.freq_total();
    const MeasurementEpoch m = rx.measure(t, user, osc.phase(), mean_df);
    for (const ChannelMeasurement& c : m.channels) {
      w.row({t, static_cast<double>(c.prn), c.elevation, c.pr, c.prr, c.range, c.range_rate,
             kSpeedOfLight * osc.phase(), kSpeedOfLight * mean_df, c.sv_clock_m, c.err.iono_m,
             c.err.tropo_m, c.err.multipath_m, c.err.multipath_mps, c.err.noise_m, c.err.noise_mps,
             c.err.sv_clock_m, c.sv_clock_rate_mps, c.broadcast_range});
    }
    prev_phase = osc.phase();
    osc.step(t, 0.0, 0.0);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr,
                 "usage: oscnav_probe oscillator|osc-init|satellites|measurements SCENARIO ...\n");
    return 2;
  }
  const std::string cmd = argv[1];
  try {
    const Scenario sc = load_scenario(argv[2]);
    if (cmd == "oscillator" && argc == 6)
      return oscillator(sc, num(argv[3]), std::atol(argv[4]), argv[5]);
    if (cmd == "osc-init" && argc == 5) return osc_init(sc, std::atol(argv[3]), argv[4]);
    if (cmd == "satellites" && argc == 7)
      return satellites(sc, num(argv[3]), num(argv[4]), num(argv[5]), argv[6]);
    if (cmd == "measurements" && argc == 6)
      return measurements(sc, num(argv[3]), num(argv[4]), argv[5]);
    std::fprintf(stderr, "oscnav_probe: bad command or argument count for '%s'\n", cmd.c_str());
    return 2;
  } catch (const ScenarioError& e) {
    std::fprintf(stderr, "oscnav_probe: scenario error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "oscnav_probe: error: %s\n", e.what());
    return 1;
  }
}
