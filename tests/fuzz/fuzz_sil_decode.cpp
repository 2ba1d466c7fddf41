// libFuzzer target: the SIL node's input path on arbitrary bytes. The first byte picks the
// channel (INS, GPS_MEAS, GPS_EPHEM, SIM_STATUS), the rest is the message: guarded decoding
// (no exception may escape), the sequence window, and for decoded messages the conversion to
// the firmware's structs and the firmware's own validation (on a fresh filter with an INS
// sample and the recorded ephemerides), which must return a defined status.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "input_guard.hpp"
#include "lcm_convert.hpp"
#include "oscnav/sim_status_t.hpp"

using namespace oscnav;

namespace {
sil::ChannelStats g_stats[4];
sil::SequenceWindow g_windows[4];

void status_ok(on_status st) {
  if (st > ON_OK || st < ON_ERR_BUFFER) std::abort();
}

on_filter* fresh_filter() {
  static on_filter f;
  static on_ephemeris_store eph;
  static bool init = false;
  if (!init) {
    on_config cfg;
    if (on_config_default(&cfg, ON_FILTER_PAPER) != ON_OK || on_init(&f, &cfg, &eph) != ON_OK)
      std::abort();
    init = true;
  }
  return &f;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int ch = data[0] % 4;
  const uint8_t* msg = data + 1;
  const size_t n = size - 1;
  sil::ChannelStats& st = g_stats[ch];
  bool wrong = false;
  on_filter* f = fresh_filter();
  const uint64_t h = sil::content_hash(msg, n);
  if (ch == 0) {
    ins_t m;
    if (!sil::guarded_decode(msg, n, m, st, wrong)) return 0;
    (void)g_windows[ch].check(m.seq, h, st);
    const on_ins_sample s = sil::to_ins(m);
    status_ok(on_ins_sample_in(f, &s));
  } else if (ch == 1) {
    gps_measurement_t m;
    if (!sil::guarded_decode(msg, n, m, st, wrong)) return 0;
    (void)g_windows[ch].check(m.seq, h, st);
    const on_gnss_epoch e = sil::to_epoch(m);
    status_ok(on_gnss_epoch_in(f, &e));
  } else if (ch == 2) {
    gps_ephemeris_t m;
    if (!sil::guarded_decode(msg, n, m, st, wrong)) return 0;
    (void)g_windows[ch].check(m.seq, h, st);
    const on_ephemeris e = sil::to_ephemeris(m);
    status_ok(on_load_ephemeris(f, &e));
  } else {
    sim_status_t m;
    if (!sil::guarded_decode(msg, n, m, st, wrong)) return 0;
    (void)g_windows[ch].check(m.seq, h, st);
  }
  on_diagnostics d;
  status_ok(on_get_diagnostics(f, &d));
  const filter_diag_t out = sil::to_filter_diag(d, 0, d.epochs, 0.0);
  if (out.num_meas < 0 || out.num_meas > 24) std::abort();
  return 0;
}
