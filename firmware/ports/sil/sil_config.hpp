// Filter configuration for a scenario file: the paper/modified choice ([filter] config), the
// clock model from the oscillator's power-law coefficients (flicker design as the truth
// simulator's), and the INS noise / baro loop numbers. Shared by the SIL node and the tests.
#pragma once
extern "C" {
#include "oscnav/on_config.h"
}
#include "oscnav_sim/scenario.hpp"

namespace oscnav::sil {
on_config config_for(const sim::Scenario& s);
}
