#include "sil_config.hpp"

#include <stdexcept>

#include "oscnav_sim/flicker.hpp"

namespace oscnav::sil {

on_config config_for(const sim::Scenario& s) {
  on_config c;
  const on_filter_kind kind = s.filter_config == "modified" ? ON_FILTER_MODIFIED : ON_FILTER_PAPER;
  if (on_config_default(&c, kind) != ON_OK) throw std::runtime_error("on_config_default failed");
  const sim::FlickerDesign fl =
      sim::design_flicker(s.oscillator.h_1, s.oscillator.flicker_tau_min_s);
  on_config_clock(&c, s.oscillator.h0, s.oscillator.h_2, fl.b1, fl.b2, fl.q1, fl.q2);
  c.q_accel = static_cast<on_real>(s.ins.accel_white_psd);
  c.q_gyro_rw = static_cast<on_real>(s.ins.gyro_rw_q);
  c.baro_sigma = static_cast<on_real>(s.baro.markov_sigma_m);
  c.baro_tau = static_cast<on_real>(s.baro.tau_s);
  c.baro_k1 = static_cast<on_real>(s.ins.baro_k1);
  c.baro_k2 = static_cast<on_real>(s.ins.baro_k2);
  c.num_select = s.filter_num_select;
  if (on_config_validate(&c) != ON_OK)
    throw std::runtime_error("filter configuration invalid for " + s.name);
  return c;
}

}  // namespace oscnav::sil
