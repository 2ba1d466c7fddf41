// Host-side glue for firmware tests: scenario -> filter config, LCM log -> firmware inputs,
// and the PIL tape format (fixed-size little-endian records shared with the Cortex-M7 build).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

extern "C" {
#include "oscnav/on_filter.h"
#include "oscnav/pil_tape.h"
}
#include "oscnav/gps_ephemeris_t.hpp"
#include "oscnav/gps_measurement_t.hpp"
#include "oscnav/ins_t.hpp"
#include "oscnav/truth_t.hpp"
#include "oscnav_sim/scenario.hpp"

namespace oscnav::fwtest {

// Filter configuration for a scenario: the paper/modified choice, the clock model from the
// scenario's oscillator coefficients (flicker design as host_sim), INS loop gains and noise.
on_config config_for(const sim::Scenario& s);

on_ins_sample to_ins(const oscnav::ins_t& m);
on_gnss_epoch to_epoch(const oscnav::gps_measurement_t& m);
on_ephemeris to_ephemeris(const oscnav::gps_ephemeris_t& m);
// Truth error state in filter order (DESIGN 4.1), range units for the clock.
void truth_state(const oscnav::truth_t& t, int32_t n, double* out);

struct Replay {
  std::vector<pil_record> tape;             // every input, in log order
  std::vector<oscnav::truth_t> truth;       // TRUTH messages, in order
};
// Reads an LCM log written by host_sim.
Replay read_log(const std::string& path);

}  // namespace oscnav::fwtest
