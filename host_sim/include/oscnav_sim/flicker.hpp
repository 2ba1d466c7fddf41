// Two-state flicker-FM shaping filter (x2f intermediate, x1f output), paper Table 1 states 4-5:
//   x2f' = -b2 x2f + w2,            E[w2 w2'] = q2 delta
//   x1f' = -b1 (x1f - x2f) + w1,    E[w1 w1'] = q1 delta
// Fitted (least max-deviation, Allan variance from the PSD integral) so that the Allan
// deviation of x1f is sqrt(2 ln2 h_-1) within +-5 % over tau_min .. 100 tau_min. The time
// constants scale with tau_min and the spectral levels with h_-1/tau_min (the Allan variance
// of a Markov process is proportional to variance, i.e. to q T). The paper's Q&A: "a shaping
// filter ... finite frequency range, but the limits are arbitrary".
#pragma once

namespace oscnav::sim {

struct FlickerDesign {
  double b1 = 0.0;  // [1/s] fast pole
  double b2 = 0.0;  // [1/s] slow pole
  double q1 = 0.0;  // [1/s] PSD of w1 (fractional frequency^2 per Hz... per s)
  double q2 = 0.0;  // [1/s] PSD of w2
};

inline FlickerDesign design_flicker(double h_1, double tau_min_s) {
  // Fit constants for a 2-decade band (design method, not a physical assumption).
  constexpr double kFastTc = 1.00925;     // T1 / tau_min
  constexpr double kSlowTc = 28.5772;     // T2 / tau_min
  constexpr double kQRatio = 28.4727;     // q1 / q2
  constexpr double kAvarPerQ2 = 5.48960;  // band geometric-mean Allan variance / (q2 tau_min)
  constexpr double kTwoLn2 = 1.38629436111989;
  FlickerDesign d;
  d.b1 = 1.0 / (kFastTc * tau_min_s);
  d.b2 = 1.0 / (kSlowTc * tau_min_s);
  d.q2 = kTwoLn2 * h_1 / (kAvarPerQ2 * tau_min_s);
  d.q1 = kQRatio * d.q2;
  return d;
}

}  // namespace oscnav::sim
