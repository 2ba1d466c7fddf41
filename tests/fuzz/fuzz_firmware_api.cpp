// libFuzzer target: the firmware API under a recorded mission with arbitrary mutations.
// Start state: a filter that has flown the first 10 epochs of the baseline mission (built
// once). Each input is a program of 4-byte instructions applied to the rest of the mission:
//   [op][field][value bytes 2]  op % 8: 0 next record as recorded, 1 next record with one
//   field replaced by a special value (NaN, +-inf, huge, tiny, int64 extremes for utime,
//   sign flip, x1000), 2 skip a record, 3 repeat the last record, 4 an ephemeris with one
//   element spoiled, 5 an epoch with channels shuffled / PRNs duplicated, 6 a time jump of
//   the following records, 7 an on_update_scalar with arbitrary z.
// After every call: the status is a defined on_status, the state, the UD factor and the
// solution are finite, D >= 0, and the solution's latitude / longitude are possible.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "world.hpp"

using namespace oscnav;

namespace {

struct Start {
  fwtest::Replay world;
  size_t next = 0;  // first tape record after the warm-up
  on_filter f;
  on_ephemeris_store eph;
};

Start* g_start = nullptr;

on_config baseline_config() {
  return fwtest::config_for(sim::load_scenario(OSCNAV_SOURCE_DIR "/scenarios/baseline.toml"));
}

void feed(on_filter& f, const pil_record& r) {
  if (r.kind == PIL_EPHEMERIS) (void)on_load_ephemeris(&f, &r.u.ephemeris);
  if (r.kind == PIL_INS) (void)on_ins_sample_in(&f, &r.u.ins);
  if (r.kind == PIL_EPOCH) (void)on_gnss_epoch_in(&f, &r.u.epoch);
}

double special(uint8_t k, double v) {
  switch (k % 10) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -std::numeric_limits<double>::infinity();
    case 3:
      return 1e300;
    case 4:
      return -1e300;
    case 5:
      return 5e-324;
    case 6:
      return -v;
    case 7:
      return v * 1000.0;
    case 8:
      return v + 1e-3;
    default:
      return 0.0;
  }
}

int64_t special_time(uint8_t k, int64_t t) {
  switch (k % 6) {
    case 0:
      return std::numeric_limits<int64_t>::max();
    case 1:
      return std::numeric_limits<int64_t>::min();
    case 2:
      return t + 3600000000LL;
    case 3:
      return t - 3600000000LL;
    case 4:
      return t + 600000LL;
    default:
      return 0;
  }
}

void spoil(pil_record& r, uint8_t field, uint8_t k) {
  if (r.kind == PIL_INS) {
    on_ins_sample& s = r.u.ins;
    double* d[] = {&s.lat,      &s.lon,         &s.h,           &s.v_ned[0],    &s.v_ned[1],
                   &s.v_ned[2], &s.attitude[0], &s.attitude[1], &s.attitude[2], &s.f_ned[0],
                   &s.f_ned[1], &s.f_ned[2],    &s.baro_alt};
    const size_t n = sizeof d / sizeof d[0];
    if (field % (n + 1) == n)
      s.utime = special_time(k, s.utime);
    else
      *d[field % (n + 1)] = special(k, *d[field % (n + 1)]);
  } else if (r.kind == PIL_EPOCH) {
    on_gnss_epoch& e = r.u.epoch;
    const int c = e.num_channels > 0 ? field % e.num_channels : 0;
    switch ((field / 16) % 7) {
      case 0:
        e.ch[c].pr = special(k, e.ch[c].pr);
        break;
      case 1:
        e.ch[c].prr = special(k, e.ch[c].prr);
        break;
      case 2:
        e.ch[c].prn = static_cast<int32_t>(k) - 100;
        break;
      case 3:
        e.utime = special_time(k, e.utime);
        break;
      case 4:
        e.rx_tow = special(k, e.rx_tow);
        break;
      case 5:
        e.num_channels = static_cast<int32_t>(k % 16) - 2;
        break;
      default:
        e.ch[c].cn0 = special(k, e.ch[c].cn0);
        break;
    }
  } else if (r.kind == PIL_EPHEMERIS) {
    on_ephemeris& e = r.u.ephemeris;
    double* d[] = {&e.toe, &e.toc,     &e.sqrt_a, &e.e,         &e.i0,  &e.omega0, &e.omega,
                   &e.m0,  &e.delta_n, &e.idot,   &e.omega_dot, &e.cuc, &e.cus,    &e.cic,
                   &e.cis, &e.crc,     &e.crs,    &e.af0,       &e.af1, &e.af2,    &e.tgd};
    *d[field % (sizeof d / sizeof d[0])] = special(k, *d[field % (sizeof d / sizeof d[0])]);
  }
}

bool finite_state(const on_filter& f) {
  for (int i = 0; i < f.n; ++i) {
    if (!std::isfinite(static_cast<double>(f.x[i])) ||
        !std::isfinite(static_cast<double>(f.x_out[i])) ||
        !std::isfinite(static_cast<double>(f.ud.d[i])) || f.ud.d[i] < 0)
      return false;
    for (int j = i + 1; j < f.n; ++j)
      if (!std::isfinite(static_cast<double>(f.ud.u[i][j]))) return false;
  }
  const on_solution& s = f.sol;
  if (f.have_ins && !(std::isfinite(s.lat) && std::fabs(s.lat) < 1.5708 && std::isfinite(s.lon) &&
                      std::fabs(s.lon) <= 3.1416 && std::isfinite(s.h) && std::isfinite(s.hpl) &&
                      std::isfinite(s.vpl)))
    return false;
  return true;
}

void check(const on_filter& f, on_status st) {
  if (st > ON_OK || st < ON_ERR_BUFFER) std::abort();
  if (!finite_state(f)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_start = new Start;
  g_start->world =
      fwtest::simulate(sim::load_scenario(OSCNAV_SOURCE_DIR "/scenarios/baseline.toml"));
  const on_config cfg = baseline_config();
  std::memset(&g_start->eph, 0, sizeof g_start->eph);
  if (on_init(&g_start->f, &cfg, &g_start->eph) != ON_OK) std::abort();
  int epochs = 0;
  const auto& tape = g_start->world.tape;
  size_t i = 0;
  for (; i < tape.size() && epochs < 10; ++i) {
    feed(g_start->f, tape[i]);
    epochs += tape[i].kind == PIL_EPOCH;
  }
  g_start->next = i;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static on_filter f;
  static on_ephemeris_store eph;
  f = g_start->f;
  eph = g_start->eph;
  f.eph = &eph;
  const auto& tape = g_start->world.tape;
  size_t next = g_start->next;
  int64_t shift = 0;
  pil_record last = tape[next];
  for (size_t p = 0; p + 4 <= size && next < tape.size(); p += 4) {
    const uint8_t op = data[p] % 8, field = data[p + 1], k = data[p + 2];
    pil_record r = tape[next];
    on_status st = ON_OK;
    switch (op) {
      case 0:
        ++next;
        break;
      case 1:
        spoil(r, field, k);
        ++next;
        break;
      case 2:
        ++next;
        continue;
      case 3:
        r = last;
        break;
      case 4: {
        for (const auto& t : tape)
          if (t.kind == PIL_EPHEMERIS && t.u.ephemeris.prn == 1 + field % 32) r = t;
        spoil(r, k, data[p + 3]);
        break;
      }
      case 5:
        if (r.kind == PIL_EPOCH && r.u.epoch.num_channels > 1) {
          std::swap(r.u.epoch.ch[0], r.u.epoch.ch[field % r.u.epoch.num_channels]);
          if (k & 1) r.u.epoch.ch[1].prn = r.u.epoch.ch[0].prn;
        }
        ++next;
        break;
      case 6:
        shift += static_cast<int64_t>(static_cast<int8_t>(k)) * 1000000LL;  // |shift| < 2^45
        if (shift > (int64_t{1} << 40) || shift < -(int64_t{1} << 40)) shift = 0;
        ++next;
        break;
      default: {
        const double u[3] = {std::cos(field * 0.1), std::sin(field * 0.1), -0.5};
        on_begin_epoch(&f);
        st = on_update_scalar(&f, 1 + k % 32, data[p + 3] & 1, u, special(data[p + 3], 30.0));
        check(f, st);
        continue;
      }
    }
    int64_t* t = r.kind == PIL_INS     ? &r.u.ins.utime
                 : r.kind == PIL_EPOCH ? &r.u.epoch.utime
                                       : nullptr;
    if (t && __builtin_add_overflow(*t, shift, t)) *t = shift > 0 ? INT64_MAX : INT64_MIN;
    if (r.kind == PIL_EPHEMERIS) st = on_load_ephemeris(&f, &r.u.ephemeris);
    if (r.kind == PIL_INS) st = on_ins_sample_in(&f, &r.u.ins);
    if (r.kind == PIL_EPOCH) st = on_gnss_epoch_in(&f, &r.u.epoch);
    check(f, st);
    last = r;
  }
  return 0;
}
