// Shared helpers for the host_sim unit tests.
#pragma once
#include <string>

#include "oscnav_sim/scenario.hpp"

namespace oscnav::sim::test {

inline std::string source_path(const std::string& rel) {
  return std::string(OSCNAV_SOURCE_DIR) + "/" + rel;
}

inline Scenario baseline() { return load_scenario(source_path("scenarios/baseline.toml")); }

// Oscillator parameters with every noise source and environment off (deterministic).
inline OscillatorParams quiet_oscillator() {
  OscillatorParams p = baseline().oscillator;
  p.h0 = p.h_1 = p.h_2 = 0.0;
  p.initial_phase_sigma_s = p.initial_freq_sigma = p.initial_aging_sigma = 0.0;
  p.temperature_enabled = p.warmup_enabled = p.vibration_enabled = false;
  p.acceleration_enabled = p.shock_enabled = false;
  return p;
}

}  // namespace oscnav::sim::test
