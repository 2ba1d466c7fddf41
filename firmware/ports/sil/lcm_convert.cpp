#include "lcm_convert.hpp"

#include <algorithm>

namespace oscnav::sil {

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

oscnav::nav_solution_t to_nav_solution(const on_solution& s, int64_t seq) {
  oscnav::nav_solution_t m{};
  m.utime = s.utime;
  m.seq = seq;
  m.lat = s.lat;
  m.lon = s.lon;
  m.h = s.h;
  for (int i = 0; i < 3; ++i) {
    m.v_ned[i] = s.v_ned[i];
    m.attitude[i] = s.attitude[i];
    m.sigma_pos_ned[i] = s.sigma_pos[i];
    m.sigma_vel_ned[i] = s.sigma_vel[i];
  }
  m.clock_bias = s.clock_bias;
  m.clock_drift = s.clock_drift;
  m.num_states = s.num_states;
  for (int i = 0; i < s.num_states && i < 24; ++i) {
    m.state[i] = static_cast<double>(s.state[i]);
    m.sigma[i] = static_cast<double>(s.sigma[i]);
  }
  m.health = s.health;
  m.flags = s.flags;
  m.hpl = s.hpl;
  m.vpl = s.vpl;
  m.status = s.status;
  return m;
}

oscnav::filter_diag_t to_filter_diag(const on_diagnostics& d, int64_t seq, int64_t epoch,
                                     double compute_us) {
  oscnav::filter_diag_t m{};
  m.utime = d.utime;
  m.seq = seq;
  m.epoch = epoch;
  m.num_meas = std::min<int32_t>(d.num_meas, 24);
  for (int k = 0; k < m.num_meas; ++k) {
    m.meas_prn[k] = d.meas_prn[k];
    m.meas_type[k] = d.meas_type[k];
    m.innovation[k] = static_cast<double>(d.innovation[k]);
    m.innovation_sigma[k] = static_cast<double>(d.innovation_sigma[k]);
    m.accepted[k] = d.accepted[k];
  }
  m.nis = static_cast<double>(d.nis);
  m.num_used_prn = d.num_used_prn;
  for (int k = 0; k < d.num_used_prn && k < 12; ++k) m.used_prn[k] = d.used_prn[k];
  m.gdop = static_cast<double>(d.gdop);
  m.compute_time_us = compute_us;
  m.rejected_gate = static_cast<int32_t>(d.rejected[ON_REJ_GATE_PR] + d.rejected[ON_REJ_GATE_PRR]);
  int64_t input = 0;
  for (int r = 0; r < ON_REJ_COUNT; ++r)
    if (r != ON_REJ_GATE_PR && r != ON_REJ_GATE_PRR) input += d.rejected[r];
  m.rejected_input = static_cast<int32_t>(input);
  m.status = d.status;
  for (int k = 0; k < m.num_meas; ++k) m.meas_test[k] = static_cast<double>(d.meas_test[k]);
  m.num_excluded = std::min<int32_t>(d.num_excluded, 12);
  for (int k = 0; k < m.num_excluded; ++k) m.excluded_prn[k] = d.excluded_prn[k];
  m.excluded_unhealthy = static_cast<int32_t>(d.excluded_unhealthy);
  m.excluded_fault = static_cast<int32_t>(d.excluded_fault);
  static_assert(static_cast<int>(ON_REJ_COUNT) == oscnav::filter_diag_t::NUM_REJECT_REASONS,
                "FILTER_DIAG carries every rejection reason");
  static_assert(static_cast<int>(ON_EVT_COUNT) == oscnav::filter_diag_t::NUM_EVENTS,
                "FILTER_DIAG carries every event");
  for (int r = 0; r < ON_REJ_COUNT; ++r)
    m.rejected_by_reason[r] = static_cast<int32_t>(d.rejected[r]);
  for (int k = 0; k < ON_EVT_COUNT; ++k) m.events[k] = static_cast<int32_t>(d.events[k]);
  return m;
}

oscnav::can_frame_t to_can_frame(const on_can_frame& f, int64_t utime, int64_t seq) {
  oscnav::can_frame_t m{};
  m.utime = utime;
  m.seq = seq;
  m.id = static_cast<int32_t>(f.id);
  m.extended = false;
  m.dlc = static_cast<int8_t>(f.dlc);
  for (int i = 0; i < 8; ++i) m.data[i] = f.data[i];
  return m;
}

}  // namespace oscnav::sil
