// In-process truth world for firmware tests: runs host_sim's Simulator for a scenario and
// collects the firmware inputs (as PIL tape records) and the truth, with no LCM in between.
#pragma once
#include <vector>

#include "fw_io.hpp"
#include "oscnav_sim/simulator.hpp"

namespace oscnav::fwtest {

inline Replay simulate(const sim::Scenario& sc) {
  sim::Simulator s(sc);
  CaptureSink sink;
  s.start(sink);
  while (s.step(sink)) {
  }
  return sink.out;
}

}  // namespace oscnav::fwtest
