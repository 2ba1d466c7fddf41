#include "fw_io.hpp"

#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>

#include "oscnav_sim/flicker.hpp"

namespace oscnav::fwtest {

on_config config_for(const sim::Scenario& s) {
  on_config c;
  const on_filter_kind kind = s.filter_config == "modified" ? ON_FILTER_MODIFIED : ON_FILTER_PAPER;
  if (on_config_default(&c, kind) != ON_OK) throw std::runtime_error("on_config_default failed");
  const sim::FlickerDesign fl = sim::design_flicker(s.oscillator.h_1, s.oscillator.flicker_tau_min_s);
  on_config_clock(&c, s.oscillator.h0, s.oscillator.h_2, fl.b1, fl.b2, fl.q1, fl.q2);
  c.q_accel = static_cast<on_real>(s.ins.accel_white_psd);
  c.q_gyro_rw = static_cast<on_real>(s.ins.gyro_rw_q);
  c.baro_sigma = static_cast<on_real>(s.baro.markov_sigma_m);
  c.baro_tau = static_cast<on_real>(s.baro.tau_s);
  c.baro_k1 = static_cast<on_real>(s.ins.baro_k1);
  c.baro_k2 = static_cast<on_real>(s.ins.baro_k2);
  return c;
}

on_ins_sample to_ins(const oscnav::ins_t& m) {
  on_ins_sample s{};
  s.utime = m.utime;
  s.lat = m.lat;
  s.lon = m.lon;
  s.h = m.h;
  for (int i = 0; i < 3; ++i) {
    s.v_ned[i] = m.v_ned[i];
    s.attitude[i] = m.attitude[i];
    s.f_ned[i] = m.f_ned[i];
  }
  s.baro_alt = m.baro_alt;
  return s;
}

on_gnss_epoch to_epoch(const oscnav::gps_measurement_t& m) {
  on_gnss_epoch e{};
  e.utime = m.utime;
  e.rx_week = m.rx_week;
  e.rx_tow = m.rx_tow;
  e.num_channels = std::min<int32_t>(m.num_channels, ON_MAX_CHANNELS);
  for (int i = 0; i < e.num_channels; ++i) {
    e.ch[i].prn = m.prn[i];
    e.ch[i].pr = m.pseudorange[i];
    e.ch[i].prr = m.pseudorange_rate[i];
    e.ch[i].cn0 = m.cn0[i];
    e.ch[i].flags = m.flags[i];
  }
  return e;
}

on_ephemeris to_ephemeris(const oscnav::gps_ephemeris_t& m) {
  on_ephemeris e{};
  e.prn = m.prn;
  e.health = m.health;
  e.week = m.week;
  e.iode = m.iode;
  e.toe = m.toe;
  e.toc = m.toc;
  e.sqrt_a = m.sqrt_a;
  e.e = m.e;
  e.i0 = m.i0;
  e.omega0 = m.omega0;
  e.omega = m.omega;
  e.m0 = m.m0;
  e.delta_n = m.delta_n;
  e.idot = m.idot;
  e.omega_dot = m.omega_dot;
  e.cuc = m.cuc;
  e.cus = m.cus;
  e.cic = m.cic;
  e.cis = m.cis;
  e.crc = m.crc;
  e.crs = m.crs;
  e.af0 = m.af0;
  e.af1 = m.af1;
  e.af2 = m.af2;
  e.tgd = m.tgd;
  return e;
}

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
