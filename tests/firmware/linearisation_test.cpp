// The measurement rows are linearised about the corrected position and velocity, so a free
// INS that has drifted far does not bias the predicted range rates (on_filter.c,
// channel_geometry). World: the static site (scenarios/static_site.toml), one hour at rest
// with the baseline's 0.01 deg/h gyros, simulated GNSS: the INS drifts more than 1 km. At the
// raw INS position each satellite's predicted rate would be off by up to |v_sat| dr / rho
// (~0.2 m/s at 1.5 km, more than the 0.15 m/s sigma the paper's filter assumes); about the
// corrected position the normalised range-rate innovations of the last 20 minutes keep a
// mean near zero for every satellite, as over the first 10 minutes before the drift.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "world.hpp"

using namespace oscnav;

namespace {

struct Stats {
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  void add(double v) {
    sum += v;
    sum2 += v * v;
    ++n;
  }
  double mean() const { return n ? sum / n : 0.0; }
  double rms() const { return n ? std::sqrt(sum2 / n) : 0.0; }
};

TEST(Linearisation, RangeRatesStayUnbiasedWhileTheFreeInsDriftsKilometres) {
  const sim::Scenario sc = sim::load_scenario(OSCNAV_SOURCE_DIR "/scenarios/static_site.toml");
  const fwtest::Replay w = fwtest::simulate(sc);
  on_config cfg = fwtest::config_for(sc);
  on_filter f;
  on_ephemeris_store eph{};
  ASSERT_EQ(on_init(&f, &cfg, &eph), ON_OK);
  std::map<int, Stats> late;  // per PRN, t > 40 min
  Stats early, late_all;      // all satellites, t < 10 min and t > 40 min
  for (const pil_record& r : w.tape) {
    if (r.kind == PIL_EPHEMERIS) on_load_ephemeris(&f, &r.u.ephemeris);
    if (r.kind == PIL_INS) ASSERT_EQ(on_ins_sample_in(&f, &r.u.ins), ON_OK);
    if (r.kind != PIL_EPOCH) continue;
    ASSERT_EQ(on_gnss_epoch_in(&f, &r.u.epoch), ON_OK)
        << "epoch at " << r.u.epoch.utime * 1e-6 << " s, " << r.u.epoch.num_channels << " channels";
    on_diagnostics d;
    on_get_diagnostics(&f, &d);
    const double t = static_cast<double>(r.u.epoch.utime) * 1e-6;
    for (int k = 0; k < d.num_meas; ++k) {
      if (d.meas_type[k] != ON_MEAS_PRR || !(d.innovation_sigma[k] > 0)) continue;
      const double q = static_cast<double>(d.innovation[k]) / d.innovation_sigma[k];
      if (t < 600.0) early.add(q);
      if (t > 2400.0) {
        late[d.meas_prn[k]].add(q);
        late_all.add(q);
      }
    }
  }
  // The condition under test: the INS has drifted more than a kilometre.
  double drift = 0.0;
  for (const truth_t& tr : w.truth)
    drift = std::fmax(drift, std::hypot(tr.ins_error[0], tr.ins_error[1]));
  ASSERT_GT(drift, 1000.0) << "the static site's INS no longer drifts: the test is void";
  ASSERT_GT(late_all.n, 200);
  // Normalised innovations: unit variance if the model is right (the paper's 0.15 m/s is
  // pessimistic here, so below 1); a bias of the size above would put |mean| near 1.
  EXPECT_LT(late_all.rms(), 1.5 * std::fmax(early.rms(), 0.3));
  // Per satellite, the mean of its late normalised innovations: a mean of 30-120 correlated
  // unit-variance samples spreads by ~0.1. Measured here: |mean| <= 0.11, their RMS 0.05;
  // linearised at the raw INS position instead: 0.08..0.31, RMS 0.22.
  double sum2 = 0.0;
  int sats = 0;
  for (const auto& [prn, s] : late) {
    if (s.n < 20) continue;
    std::printf("PRN %2d: %3d late range-rate innovations, mean %+.3f, rms %.3f\n", prn, s.n,
                s.mean(), s.rms());
    EXPECT_LT(std::fabs(s.mean()), 0.25) << "PRN " << prn << ": range-rate innovations biased";
    sum2 += s.mean() * s.mean();
    ++sats;
  }
  ASSERT_GE(sats, 5);
  EXPECT_LT(std::sqrt(sum2 / sats), 0.12) << "range-rate innovations biased per satellite";
}

}  // namespace
