// The truth simulator's TRUTH message as the filter's error state: what an estimate is compared
// with (NEES, the fault campaign, the replay tools). Header-only, so the double and the float
// test builds use the same definition.
#pragma once
#include <cstdint>

#include "oscnav/nav_solution_t.hpp"
#include "oscnav/on_config.h"
#include "oscnav/truth_t.hpp"

namespace oscnav::harness {

// Truth error state in filter order (nav_solution_t::S_*), clock states in range units [m],
// [m/s]; nb = 20 or 21 states (on_filter.nb). Range-bias states have no truth here: the truth
// world's ranging errors are not per-slot states (compare them over [0, nb) only).
inline void truth_state(const oscnav::truth_t& t, int32_t nb, double* out) {
  constexpr double c = 299792458.0;  // [m/s]
  for (int i = 0; i < oscnav::nav_solution_t::NUM_INS_STATES; ++i) out[i] = t.ins_error[i];
  const bool warm = nb > ON_S_WARMUP;
  out[ON_S_B] = c * t.clock_phase;
  // The filter's d is every frequency error it does not model as x1f or w (DESIGN 4.2).
  out[ON_S_D] = c * (t.clock_freq_total - t.clock_x1f - (warm ? t.clock_df_w : 0.0));
  out[ON_S_X1F] = c * t.clock_x1f;
  out[ON_S_X2F] = c * t.clock_x2f;
  if (warm) out[ON_S_WARMUP] = c * t.clock_df_w;
}

}  // namespace oscnav::harness
