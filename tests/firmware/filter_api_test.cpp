// Firmware API: every entry validates its input; rejects leave the filter untouched and are
// counted by reason. Plus the chi-square gate on a 300 m satellite-clock step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "world.hpp"

using namespace oscnav;

namespace {
const double kNaN = std::numeric_limits<double>::quiet_NaN();

sim::Scenario baseline() {
  return sim::load_scenario(OSCNAV_SOURCE_DIR "/scenarios/baseline.toml");
}

const fwtest::Replay& world() {
  static const fwtest::Replay w = fwtest::simulate(baseline());
  return w;
}

// A copy of a filter with its own copy of the ephemeris store, to spoil without touching the
// original's (the copy's store pointer points at its own member, so it is not copyable).
struct FilterCopy {
  on_filter f;
  on_ephemeris_store eph;
  FilterCopy(const on_filter& src, const on_ephemeris_store& src_eph) : f(src), eph(src_eph) {
    f.eph = &eph;
  }
  FilterCopy(const FilterCopy&) = delete;
  FilterCopy& operator=(const FilterCopy&) = delete;
};

struct Fixture : ::testing::Test {
  on_filter f;
  on_ephemeris_store eph{};
  on_config cfg;
  void SetUp() override {
    cfg = fwtest::config_for(baseline());
    ASSERT_EQ(on_init(&f, &cfg, &eph), ON_OK);
  }
  // Feeds the tape up to (excluding) the k-th epoch record; returns that epoch.
  on_gnss_epoch feed_until_epoch(int k) {
    int seen = 0;
    for (const pil_record& r : world().tape) {
      if (r.kind == PIL_EPHEMERIS) {
        EXPECT_EQ(on_load_ephemeris(&f, &r.u.ephemeris), ON_OK);
      }
      if (r.kind == PIL_INS) {
        EXPECT_EQ(on_ins_sample_in(&f, &r.u.ins), ON_OK);
      }
      if (r.kind == PIL_EPOCH) {
        if (seen == k) return r.u.epoch;
        EXPECT_EQ(on_gnss_epoch_in(&f, &r.u.epoch), ON_OK);
        ++seen;
      }
    }
    ADD_FAILURE() << "tape has no epoch " << k;
    return {};
  }
  bool same_state(const on_filter& a) const {
    return std::memcmp(a.x, f.x, sizeof f.x) == 0 && std::memcmp(&a.ud, &f.ud, sizeof f.ud) == 0 &&
           std::memcmp(a.x_out, f.x_out, sizeof f.x_out) == 0 && a.ins.utime == f.ins.utime;
  }
};
}  // namespace

TEST(FilterConfig, RejectsBadConfiguration) {
  on_config c;
  ASSERT_EQ(on_config_default(&c, ON_FILTER_PAPER), ON_OK);
  on_filter f;
  on_ephemeris_store eph{};
  EXPECT_EQ(on_init(nullptr, &c, &eph), ON_ERR_NULL);
  EXPECT_EQ(on_init(&f, nullptr, &eph), ON_ERR_NULL);
  EXPECT_EQ(on_init(&f, &c, nullptr), ON_ERR_NULL);
  on_config bad = c;
  bad.r_pr = static_cast<on_real>(-1.0);
  EXPECT_EQ(on_init(&f, &bad, &eph), ON_ERR_CONFIG);
  bad = c;
  bad.num_select = 3;
  EXPECT_EQ(on_init(&f, &bad, &eph), ON_ERR_CONFIG);
  bad = c;
  bad.p0_sigma[5] = static_cast<on_real>(kNaN);
  EXPECT_EQ(on_init(&f, &bad, &eph), ON_ERR_CONFIG);
  bad = c;
  bad.kind = static_cast<on_filter_kind>(7);
  EXPECT_EQ(on_init(&f, &bad, &eph), ON_ERR_CONFIG);
  EXPECT_EQ(on_config_default(&c, ON_FILTER_MODIFIED), ON_OK);
  EXPECT_EQ(on_config_num_states(&c), 21);
  EXPECT_NEAR(static_cast<double>(c.p0_sigma[ON_S_WARMUP]), 3.05, 1e-6);  // [paper]
}

TEST_F(Fixture, EphemerisValidation) {
  on_ephemeris e = world().tape[0].u.ephemeris;
  ASSERT_EQ(world().tape[0].kind, PIL_EPHEMERIS);
  const on_filter before = f;
  const on_ephemeris_store store_before = eph;
  on_ephemeris bad = e;
  bad.sqrt_a = kNaN;
  EXPECT_EQ(on_load_ephemeris(&f, &bad), ON_ERR_BAD_EPHEMERIS);
  bad = e;
  bad.e = 0.5;
  EXPECT_EQ(on_load_ephemeris(&f, &bad), ON_ERR_BAD_EPHEMERIS);
  bad = e;
  bad.prn = 40;
  EXPECT_EQ(on_load_ephemeris(&f, &bad), ON_ERR_BAD_EPHEMERIS);
  bad = e;
  bad.toe = -5.0;
  EXPECT_EQ(on_load_ephemeris(&f, &bad), ON_ERR_BAD_EPHEMERIS);
  EXPECT_EQ(on_load_ephemeris(&f, nullptr), ON_ERR_NULL);
  EXPECT_EQ(f.diag.rejected[ON_REJ_BAD_EPHEMERIS], 4);
  EXPECT_EQ(std::memcmp(&store_before, &eph, sizeof eph), 0);
  EXPECT_TRUE(same_state(before));
  EXPECT_EQ(on_load_ephemeris(&f, &e), ON_OK);
}

// The navigation message repeats every 30 s: a repeat of the held set (same IODE and toe) is
// ignored and counted; a set with a new IODE replaces it, counted as new.
TEST_F(Fixture, EphemerisRepeatIsIgnoredAndANewIodeAccepted) {
  const on_ephemeris e = world().tape[0].u.ephemeris;
  ASSERT_EQ(on_load_ephemeris(&f, &e), ON_OK);
  EXPECT_EQ(f.diag.events[ON_EVT_EPHEMERIS_NEW], 1);
  on_ephemeris repeat = e;
  repeat.af0 += 1e-6;  // same IODE and toe: the held set is kept, whatever the other terms say
  EXPECT_EQ(on_load_ephemeris(&f, &repeat), ON_OK);
  EXPECT_EQ(on_load_ephemeris(&f, &e), ON_OK);
  EXPECT_EQ(f.diag.events[ON_EVT_EPHEMERIS_REPEAT], 2);
  EXPECT_EQ(f.diag.events[ON_EVT_EPHEMERIS_NEW], 1);
  EXPECT_EQ(eph.eph[e.prn].af0, e.af0);
  on_ephemeris changed = repeat;
  changed.iode = (e.iode + 1) % 256;
  EXPECT_EQ(on_load_ephemeris(&f, &changed), ON_OK);
  EXPECT_EQ(f.diag.events[ON_EVT_EPHEMERIS_NEW], 2);
  EXPECT_EQ(eph.eph[e.prn].af0, changed.af0);
  EXPECT_EQ(eph.eph[e.prn].iode, changed.iode);
  on_ephemeris new_toe = changed;
  new_toe.toe += 7200.0;  // a new upload with a recycled IODE is still a new set
  EXPECT_EQ(on_load_ephemeris(&f, &new_toe), ON_OK);
  EXPECT_EQ(f.diag.events[ON_EVT_EPHEMERIS_NEW], 3);
  EXPECT_EQ(eph.eph[e.prn].toe, new_toe.toe);
  on_ephemeris bad_repeat = new_toe;
  bad_repeat.sqrt_a = kNaN;  // a malformed copy is refused before the repeat test
  EXPECT_EQ(on_load_ephemeris(&f, &bad_repeat), ON_ERR_BAD_EPHEMERIS);
  EXPECT_EQ(f.diag.events[ON_EVT_EPHEMERIS_REPEAT], 2);
}

TEST_F(Fixture, InsSampleValidation) {
  (void)feed_until_epoch(3);
  const on_filter before = f;
  on_ins_sample s = f.ins;
  s.utime += 20000;
  on_ins_sample bad = s;
  bad.v_ned[1] = kNaN;
  EXPECT_EQ(on_ins_sample_in(&f, &bad), ON_ERR_NONFINITE);
  bad = s;
  bad.f_ned[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(on_ins_sample_in(&f, &bad), ON_ERR_NONFINITE);
  bad = s;
  bad.lat = 2.0;
  EXPECT_EQ(on_ins_sample_in(&f, &bad), ON_ERR_RANGE);
  bad = s;
  bad.v_ned[0] = 5000.0;
  EXPECT_EQ(on_ins_sample_in(&f, &bad), ON_ERR_RANGE);
  bad = s;
  bad.utime = f.ins.utime;  // not after the last sample
  EXPECT_EQ(on_ins_sample_in(&f, &bad), ON_ERR_TIME_BACKWARDS);
  bad.utime = f.ins.utime - 20000;
  EXPECT_EQ(on_ins_sample_in(&f, &bad), ON_ERR_TIME_BACKWARDS);
  bad = s;
  bad.lat = 0.5 * M_PI - 1e-12;  // inside [-pi/2, pi/2] but at the pole: refused
  EXPECT_EQ(on_ins_sample_in(&f, &bad), ON_ERR_RANGE);
  EXPECT_EQ(on_ins_sample_in(&f, nullptr), ON_ERR_NULL);
  EXPECT_TRUE(same_state(before));
  EXPECT_EQ(f.diag.rejected[ON_REJ_NONFINITE], 2);
  EXPECT_EQ(f.diag.rejected[ON_REJ_RANGE], 3);
  EXPECT_EQ(f.diag.rejected[ON_REJ_TIME_BACKWARDS], 2);
  EXPECT_EQ(on_ins_sample_in(&f, &s), ON_OK);
}

TEST_F(Fixture, GnssEpochValidation) {
  const on_gnss_epoch e = feed_until_epoch(5);
  const on_filter before = f;
  on_gnss_epoch bad = e;
  bad.ch[2].pr = kNaN;
  EXPECT_EQ(on_gnss_epoch_in(&f, &bad), ON_ERR_NONFINITE);
  bad = e;
  bad.ch[1].prr = 1e6;
  EXPECT_EQ(on_gnss_epoch_in(&f, &bad), ON_ERR_RANGE);
  bad = e;
  bad.num_channels = 13;
  EXPECT_EQ(on_gnss_epoch_in(&f, &bad), ON_ERR_RANGE);
  bad = e;
  bad.ch[3].prn = bad.ch[0].prn;
  EXPECT_EQ(on_gnss_epoch_in(&f, &bad), ON_ERR_DUPLICATE_PRN);
  bad = e;
  bad.utime = f.diag.utime;  // same time as the last epoch
  EXPECT_EQ(on_gnss_epoch_in(&f, &bad), ON_ERR_TIME_BACKWARDS);
  bad = e;
  bad.utime = e.utime + 1000000;  // 1 s away from the INS time
  EXPECT_EQ(on_gnss_epoch_in(&f, &bad), ON_ERR_TIME_GAP);
  EXPECT_EQ(on_gnss_epoch_in(&f, nullptr), ON_ERR_NULL);
  EXPECT_TRUE(same_state(before));
  EXPECT_EQ(f.diag.rejected[ON_REJ_NONFINITE], 1);
  EXPECT_EQ(f.diag.rejected[ON_REJ_RANGE], 2);
  EXPECT_EQ(f.diag.rejected[ON_REJ_DUPLICATE_PRN], 1);
  // Unusable satellites are skipped and counted, the others still used. Each case spoils its
  // own copy of the filter and of the store.
  FilterCopy g(f, eph);
  on_gnss_epoch partial = e;
  g.eph.valid[partial.ch[0].prn] = 0;  // forget one satellite's ephemeris
  EXPECT_EQ(on_gnss_epoch_in(&g.f, &partial), ON_OK);
  EXPECT_EQ(g.f.diag.rejected[ON_REJ_NO_EPHEMERIS] - f.diag.rejected[ON_REJ_NO_EPHEMERIS], 1);
  FilterCopy h(f, eph);
  h.eph.eph[e.ch[1].prn].health = 1;
  EXPECT_EQ(on_gnss_epoch_in(&h.f, &e), ON_OK);
  // (the 2020-01-01 almanac has an unhealthy SV in view, already counted every epoch)
  EXPECT_EQ(h.f.diag.excluded_unhealthy - f.diag.excluded_unhealthy -
                (g.f.diag.excluded_unhealthy - f.diag.excluded_unhealthy),
            1);
  for (int k = 0; k < h.f.diag.num_used_prn; ++k) EXPECT_NE(h.f.diag.used_prn[k], e.ch[1].prn);
  // The store is caller-owned: an entry spoiled behind the filter's back (not through
  // on_load_ephemeris) is re-checked at use, counted as a bad ephemeris and skipped.
  for (const auto spoil : {0, 1}) {
    FilterCopy s(f, eph);
    if (spoil == 0)
      s.eph.eph[e.ch[2].prn].sqrt_a = kNaN;
    else
      s.eph.eph[e.ch[2].prn].prn = e.ch[2].prn + 1;  // stored under the wrong PRN
    EXPECT_EQ(on_gnss_epoch_in(&s.f, &e), ON_OK);
    EXPECT_EQ(s.f.diag.rejected[ON_REJ_BAD_EPHEMERIS] - f.diag.rejected[ON_REJ_BAD_EPHEMERIS], 1);
    for (int k = 0; k < s.f.diag.num_used_prn; ++k) EXPECT_NE(s.f.diag.used_prn[k], e.ch[2].prn);
    for (int i = 0; i < s.f.n; ++i) EXPECT_TRUE(std::isfinite(static_cast<double>(s.f.x[i])));
  }
  // An ephemeris a week old is held (not "no ephemeris") but stale at this time: counted as
  // such, the satellite skipped, the others used.
  {
    FilterCopy s(f, eph);
    s.eph.eph[e.ch[3].prn].week -= 1;
    EXPECT_EQ(on_gnss_epoch_in(&s.f, &e), ON_OK);
    EXPECT_EQ(s.f.diag.rejected[ON_REJ_EPHEMERIS_STALE] - f.diag.rejected[ON_REJ_EPHEMERIS_STALE],
              1);
    EXPECT_EQ(s.f.diag.rejected[ON_REJ_NO_EPHEMERIS], f.diag.rejected[ON_REJ_NO_EPHEMERIS]);
    EXPECT_EQ(s.f.diag.rejected[ON_REJ_GEOMETRY], f.diag.rejected[ON_REJ_GEOMETRY]);
    for (int k = 0; k < s.f.diag.num_used_prn; ++k) EXPECT_NE(s.f.diag.used_prn[k], e.ch[3].prn);
  }
  EXPECT_EQ(on_gnss_epoch_in(&f, &e), ON_OK);
}

// A caller's error in the low-level API (an unknown measurement type) is a configuration error,
// not a numerical one, and leaves the estimate untouched.
TEST_F(Fixture, UnknownMeasurementTypeIsAConfigurationError) {
  feed_until_epoch(3);
  const double u[3] = {0.0, 0.0, -1.0};
  on_begin_epoch(&f);
  const on_filter before = f;
  EXPECT_EQ(on_update_scalar(&f, 5, 7, u, 1.0), ON_ERR_CONFIG);
  EXPECT_EQ(f.diag.rejected[ON_REJ_CONFIG], 1);
  EXPECT_EQ(f.diag.rejected[ON_REJ_NUMERIC], 0);
  EXPECT_EQ(std::memcmp(f.x, before.x, sizeof f.x), 0);
  EXPECT_EQ(on_update_scalar(&f, 5, ON_MEAS_PR, u, 1.0), ON_OK);
}

// The reported 1-sigma of the total clock drift is sqrt(h P h') over d, x1f (, w) with their
// correlations, from the full covariance; the diagonal-only sum it replaces differs from it.
TEST_F(Fixture, SolutionAndDiagnosticsNeedInit) {
  on_filter raw;
  std::memset(&raw, 0, sizeof raw);
  on_solution s;
  on_diagnostics d;
  EXPECT_EQ(on_get_solution(&raw, &s), ON_ERR_NOT_INIT);
  EXPECT_EQ(on_get_diagnostics(&raw, &d), ON_ERR_NOT_INIT);
  EXPECT_EQ(on_get_solution(&f, nullptr), ON_ERR_NULL);
  on_gnss_epoch e{};
  EXPECT_EQ(on_gnss_epoch_in(&f, &e), ON_ERR_NOT_INIT);  // no INS sample yet
  EXPECT_EQ(on_get_solution(&f, &s), ON_OK);
  EXPECT_EQ(s.health, 2);
}

// A 300 m step of one used satellite's clock is rejected by the gate, every epoch, counted.
TEST_F(Fixture, SatelliteClockStepIsRejectedByTheGate) {
  on_gnss_epoch e = feed_until_epoch(12);  // after two minutes: the filter has converged
  const int32_t victim = f.diag.used_prn[0];
  int epochs_after = 0;
  // Run the rest of the mission with the step applied to `victim` from epoch 12 on.
  int seen = 0;
  const int64_t gate_before = f.diag.rejected[ON_REJ_GATE_PR];
  for (const pil_record& r : world().tape) {
    if (r.kind == PIL_INS && r.u.ins.utime > f.ins.utime) {
      ASSERT_EQ(on_ins_sample_in(&f, &r.u.ins), ON_OK);
    }
    if (r.kind == PIL_EPOCH && seen++ >= 12) {
      on_gnss_epoch ep = r.u.epoch;
      for (int i = 0; i < ep.num_channels; ++i)
        if (ep.ch[i].prn == victim) ep.ch[i].pr += 300.0;
      ASSERT_EQ(on_gnss_epoch_in(&f, &ep), ON_OK);
      bool victim_used = false;
      for (int k = 0; k < f.diag.num_meas; ++k)
        if (f.diag.meas_prn[k] == victim && f.diag.meas_type[k] == 0) {
          victim_used = true;
          EXPECT_EQ(f.diag.accepted[k], 0) << "300 m step accepted at epoch " << seen;
        }
      epochs_after += victim_used ? 1 : 0;
    }
  }
  (void)e;
  EXPECT_GT(epochs_after, 0);
  EXPECT_EQ(f.diag.rejected[ON_REJ_GATE_PR] - gate_before, epochs_after);
  EXPECT_LT(f.sol.sigma_pos[0], 10.0);
}
