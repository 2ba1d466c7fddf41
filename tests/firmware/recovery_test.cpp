// Reliability findings at the firmware API, each a test that failed before its fix: the pole,
// longitude wrap, int64 time tags at the extremes (undefined behaviour under UBSan before),
// a bogus future time tag, INS discontinuities, absurd but finite ephemerides, T_GD, and
// unhealthy satellites kept out of the rejected-input count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "world.hpp"

using namespace oscnav;

namespace {

sim::Scenario baseline() {
  return sim::load_scenario(OSCNAV_SOURCE_DIR "/scenarios/baseline.toml");
}

const fwtest::Replay& world() {
  static const fwtest::Replay w = fwtest::simulate(baseline());
  return w;
}

struct Recovery : ::testing::Test {
  on_filter f;
  on_ephemeris_store eph{};
  void SetUp() override {
    const on_config cfg = fwtest::config_for(baseline());
    ASSERT_EQ(on_init(&f, &cfg, &eph), ON_OK);
  }
  // Feeds the recorded mission from record index `from` to `to`; calls `each` per record
  // after feeding it. Returns the number of accepted epochs.
  template <typename F>
  int feed(size_t from, size_t to, F each) {
    int accepted = 0;
    const auto& tape = world().tape;
    for (size_t i = from; i < to && i < tape.size(); ++i) {
      const pil_record& r = tape[i];
      if (r.kind == PIL_EPHEMERIS) (void)on_load_ephemeris(&f, &r.u.ephemeris);
      if (r.kind == PIL_INS) (void)on_ins_sample_in(&f, &r.u.ins);
      if (r.kind == PIL_EPOCH) accepted += on_gnss_epoch_in(&f, &r.u.epoch) == ON_OK;
      each(r);
    }
    return accepted;
  }
  int feed(size_t from, size_t to) {
    return feed(from, to, [](const pil_record&) {});
  }
  size_t index_of_epoch(int k) const {
    int seen = 0;
    const auto& tape = world().tape;
    for (size_t i = 0; i < tape.size(); ++i)
      if (tape[i].kind == PIL_EPOCH && seen++ == k) return i;
    return tape.size();
  }
  bool output_possible() const {
    on_solution s;
    on_get_solution(&f, &s);
    return std::isfinite(s.lat) && std::fabs(s.lat) < 0.5 * M_PI && std::isfinite(s.lon) &&
           std::fabs(s.lon) <= M_PI && s.h > -1000.0 && s.h < 1e5 && std::isfinite(s.hpl);
  }
};

}  // namespace

// Finding: an INS sample at latitude pi/2 passed validation and drove the output to lat
// -43 rad. Now refused (and counted); the output stays possible.
TEST_F(Recovery, PoleRefused) {
  const size_t k = index_of_epoch(10);
  feed(0, k);
  on_ins_sample s = f.ins;
  s.utime += 20000;
  for (const double lat : {0.5 * M_PI, -0.5 * M_PI, 1.5621}) {  // 1.5621 rad > 89.5 deg
    s.lat = lat;
    EXPECT_EQ(on_ins_sample_in(&f, &s), ON_ERR_RANGE) << lat;
  }
  EXPECT_EQ(f.diag.rejected[ON_REJ_RANGE], 3);
  EXPECT_TRUE(output_possible());
  EXPECT_GT(feed(k, world().tape.size()), 30);
  EXPECT_TRUE(output_possible());
}

// Finding: longitude was not wrapped. A longitude off by a whole turn gives the same output.
TEST_F(Recovery, LongitudeWrapped) {
  const size_t k = index_of_epoch(10);
  feed(0, k);
  on_filter g = f;
  g.eph = &eph;
  on_ins_sample s = world().tape[k + 1].kind == PIL_INS ? world().tape[k + 1].u.ins : f.ins;
  s.utime = f.ins.utime + 20000;
  on_ins_sample t = s;
  t.lon += 2.0 * M_PI;
  ASSERT_EQ(on_ins_sample_in(&f, &s), ON_OK);
  ASSERT_EQ(on_ins_sample_in(&g, &t), ON_OK);
  EXPECT_NEAR(f.sol.lon, g.sol.lon, 1e-12);
  EXPECT_LE(std::fabs(g.sol.lon), M_PI);
}

// Finding (fuzzer, UBSan): a utime near INT64_MIN / INT64_MAX overflowed a signed subtraction.
// Now the differences saturate; the filter survives and navigation resumes on genuine data.
TEST_F(Recovery, ExtremeTimeTagsNoOverflowAndRecovery) {
  const size_t k = index_of_epoch(10);
  feed(0, k);
  for (const int64_t t : {std::numeric_limits<int64_t>::max(), std::numeric_limits<int64_t>::min(),
                          std::numeric_limits<int64_t>::max() - 1, int64_t{0}}) {
    on_ins_sample s = f.ins;
    s.utime = t;
    const on_status st = on_ins_sample_in(&f, &s);
    EXPECT_TRUE(st == ON_ERR_TIME_GAP || st == ON_ERR_TIME_BACKWARDS) << st;
    on_gnss_epoch e = world().tape[k].u.epoch;
    e.utime = t;
    const on_status se = on_gnss_epoch_in(&f, &e);
    EXPECT_LE(se, ON_OK);
    EXPECT_GE(se, ON_ERR_BUFFER);
    EXPECT_TRUE(output_possible());
  }
  const int after = feed(k, world().tape.size());
  EXPECT_GE(after, 35) << "navigation must resume on the genuine data";
  EXPECT_TRUE(output_possible());
  EXPECT_EQ(f.sol.health, ON_HEALTH_GOOD);
}

// Finding (SIL): one INS message far in the future made every later genuine sample "time
// backwards" for the rest of the run. Now a lone jump is refused (counted) and the genuine
// samples go on as if nothing happened; a jump confirmed by 3 consistent samples is a real
// time-base jump (re-anchored, TimeJumps in the fault campaign).
TEST_F(Recovery, BogusFutureSampleDoesNotLockOut) {
  const size_t k = index_of_epoch(10);
  feed(0, k);
  for (const int64_t jump : {int64_t{3600} * 1000000, int64_t{-3600} * 1000000}) {
    on_ins_sample s = f.ins;
    s.utime += jump;
    s.lat = 0.0;  // a garbage message: elsewhere in time and space
    s.lon = 0.0;
    EXPECT_NE(on_ins_sample_in(&f, &s), ON_OK);
  }
  EXPECT_EQ(f.diag.rejected[ON_REJ_TIME_GAP], 1);
  EXPECT_EQ(f.diag.rejected[ON_REJ_TIME_BACKWARDS], 1);
  const int after = feed(k, world().tape.size());
  EXPECT_GE(after, 38);
  EXPECT_EQ(f.diag.events[ON_EVT_TIME_JUMP], 0);
  EXPECT_EQ(f.diag.events[ON_EVT_REANCHOR], 0);
  EXPECT_EQ(f.sol.health, ON_HEALTH_GOOD);
}

// One INS sample off the track is refused as a discontinuity; three in a row that agree
// with each other are an INS reset (accepted, re-anchored).
TEST_F(Recovery, InsDiscontinuityRefusedUnlessConfirmed) {
  const size_t k = index_of_epoch(10);
  feed(0, k);
  on_ins_sample s = f.ins;
  s.utime += 20000;
  s.lat += 0.01;  // 64 km away
  EXPECT_EQ(on_ins_sample_in(&f, &s), ON_ERR_RANGE);
  EXPECT_EQ(f.diag.rejected[ON_REJ_INS_JUMP], 1);
  s.lat -= 0.01;
  EXPECT_EQ(on_ins_sample_in(&f, &s), ON_OK);
  for (int i = 0; i < 3; ++i) {
    s.utime += 20000;
    s.lat += i == 0 ? 0.01 : 0.0;
    const on_status st = on_ins_sample_in(&f, &s);
    EXPECT_EQ(st, i < 2 ? ON_ERR_RANGE : ON_OK) << i;
  }
  EXPECT_EQ(f.diag.events[ON_EVT_INS_RESET], 1);
  EXPECT_EQ(f.pending_reanchor, 1);
}

// Finding: ephemerides with absurd but finite elements passed. Each element just inside its
// LNAV field range is accepted, just outside (and at 1e300) refused.
TEST_F(Recovery, EphemerisElementsRangeChecked) {
  on_ephemeris good{};
  for (const auto& r : world().tape)
    if (r.kind == PIL_EPHEMERIS) {
      good = r.u.ephemeris;
      break;
    }
  ASSERT_EQ(on_ephemeris_check(&good), ON_OK);
  struct Case {
    double on_ephemeris::*field;
    double beyond;
  };
  const double sc = M_PI;
  const Case cases[] = {{&on_ephemeris::i0, 1e300},         {&on_ephemeris::i0, 1.3},
                        {&on_ephemeris::crs, 1e300},        {&on_ephemeris::crs, 1025.0},
                        {&on_ephemeris::crc, -1025.0},      {&on_ephemeris::cuc, 6.2e-5},
                        {&on_ephemeris::cus, -6.2e-5},      {&on_ephemeris::cic, 6.2e-5},
                        {&on_ephemeris::cis, 6.2e-5},       {&on_ephemeris::delta_n, 1.2e-8},
                        {&on_ephemeris::idot, 3.0e-9},      {&on_ephemeris::omega_dot, -3.0e-6},
                        {&on_ephemeris::omega0, 1.01 * sc}, {&on_ephemeris::omega, -1.01 * sc},
                        {&on_ephemeris::m0, 1e300},         {&on_ephemeris::af0, 9.8e-4},
                        {&on_ephemeris::af1, 3.8e-9},       {&on_ephemeris::af2, 3.6e-15},
                        {&on_ephemeris::tgd, 6.0e-8},       {&on_ephemeris::e, 0.06},
                        {&on_ephemeris::sqrt_a, 1e300}};
  for (const Case& c : cases) {
    on_ephemeris bad = good;
    bad.*(c.field) = c.beyond;
    EXPECT_EQ(on_ephemeris_check(&bad), ON_ERR_BAD_EPHEMERIS) << c.beyond;
    EXPECT_EQ(on_load_ephemeris(&f, &bad), ON_ERR_BAD_EPHEMERIS);
  }
  on_ephemeris edge = good;  // realistic non-zero values well inside every range
  edge.crs = 1000.0;
  edge.cuc = 6.0e-5;
  edge.delta_n = 1.1e-8;
  edge.idot = 2.9e-9;
  edge.af0 = 9.7e-4;
  edge.tgd = -5.9e-8;
  EXPECT_EQ(on_ephemeris_check(&edge), ON_OK);
}

// T_GD: the L1 C/A clock is dt_SV - T_GD (IS-GPS-200 20.3.3.3.3.2).
TEST(Ephemeris, GroupDelayApplied) {
  on_ephemeris e{};
  for (const auto& r : world().tape)
    if (r.kind == PIL_EPHEMERIS) {
      e = r.u.ephemeris;
      break;
    }
  on_ephemeris g = e;
  e.tgd = 0.0;
  g.tgd = 7.5e-9;
  on_sat_state a, b;
  ASSERT_EQ(on_sat_state_at(&e, e.week, e.toe + 100.0, &a), ON_OK);
  ASSERT_EQ(on_sat_state_at(&g, g.week, g.toe + 100.0, &b), ON_OK);
  EXPECT_NEAR(a.clock - b.clock, 7.5e-9, 1e-18);
  EXPECT_EQ(a.pos[0], b.pos[0]);
  EXPECT_EQ(a.clock_rate, b.clock_rate);
}

// Finding: rejected_input rose every epoch of a clean run (one unhealthy satellite). The
// unhealthy satellite is counted apart; a clean run rejects nothing.
TEST_F(Recovery, CleanRunRejectsNothing) {
  EXPECT_GE(feed(0, world().tape.size()), 48);
  for (int r = 0; r < ON_REJ_COUNT; ++r)
    if (r != ON_REJ_GATE_PR && r != ON_REJ_GATE_PRR) EXPECT_EQ(f.diag.rejected[r], 0) << r;
  EXPECT_GT(f.diag.excluded_unhealthy, 0) << "the 2020-01-01 almanac has an unhealthy SV in view";
  for (int k = 0; k < ON_EVT_EPHEMERIS_NEW; ++k)
    if (k != ON_EVT_FAULT_DETECTED) EXPECT_EQ(f.diag.events[k], 0) << k;
  // The ephemeris store's normal flow: each of the 31 sets once, then its 30-s repeats.
  EXPECT_EQ(f.diag.events[ON_EVT_EPHEMERIS_NEW], 31);
  EXPECT_EQ(f.diag.events[ON_EVT_EPHEMERIS_REPEAT], 31 * 16);
}
