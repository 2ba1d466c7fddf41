#include "fw_io.hpp"

#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "sil_config.hpp"

namespace oscnav::fwtest {

on_config config_for(const sim::Scenario& s) { return sil::config_for(s); }

void truth_state(const oscnav::truth_t& t, int32_t n, double* out) {
  constexpr double c = 299792458.0;
  for (int i = 0; i < 16; ++i) out[i] = t.ins_error[i];
  const bool warm = n > ON_S_WARMUP;
  out[ON_S_B] = c * t.clock_phase;
  out[ON_S_D] = c * (t.clock_freq_total - t.clock_x1f - (warm ? t.clock_df_w : 0.0));
  out[ON_S_X1F] = c * t.clock_x1f;
  out[ON_S_X2F] = c * t.clock_x2f;
  if (warm) out[ON_S_WARMUP] = c * t.clock_df_w;
}

Replay read_log(const std::string& path) {
  lcm::LogFile log(path, "r");
  if (!log.good()) throw std::runtime_error("cannot open log " + path);
  Replay r;
  for (const lcm::LogEvent* ev = log.readNextEvent(); ev; ev = log.readNextEvent()) {
    pil_record rec{};
    const std::string ch = ev->channel;
    if (ch == "INS") {
      oscnav::ins_t m;
      m.decode(ev->data, 0, ev->datalen);
      rec.kind = PIL_INS;
      rec.u.ins = to_ins(m);
    } else if (ch == "GPS_MEAS") {
      oscnav::gps_measurement_t m;
      m.decode(ev->data, 0, ev->datalen);
      rec.kind = PIL_EPOCH;
      rec.u.epoch = to_epoch(m);
    } else if (ch == "GPS_EPHEM") {
      oscnav::gps_ephemeris_t m;
      m.decode(ev->data, 0, ev->datalen);
      rec.kind = PIL_EPHEMERIS;
      rec.u.ephemeris = to_ephemeris(m);
    } else if (ch == "TRUTH") {
      oscnav::truth_t m;
      m.decode(ev->data, 0, ev->datalen);
      r.truth.push_back(m);
      continue;
    } else {
      continue;
    }
    r.tape.push_back(rec);
  }
  return r;
}

}  // namespace oscnav::fwtest
