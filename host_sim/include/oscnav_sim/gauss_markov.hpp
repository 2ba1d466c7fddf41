// Scalar first-order Gauss-Markov process x' = -x/tau + w, discretised exactly:
// x_{k+1} = e^{-dt/tau} x_k + sqrt(sigma^2 (1 - e^{-2 dt/tau})) n_k  (Brown & Hwang 4.2).
#pragma once
#include <cmath>

#include "oscnav_sim/rng.hpp"

namespace oscnav::sim {

class GaussMarkov {
 public:
  GaussMarkov() = default;
  // Starts in steady state, x0 ~ N(0, sigma^2).
  GaussMarkov(double sigma, double tau_s, Rng& rng) : sigma_(sigma), tau_(tau_s) {
    x_ = sigma_ * rng.normal();
  }
  double value() const { return x_; }
  void step(double dt, Rng& rng) {
    const double a = std::exp(-dt / tau_);
    x_ = a * x_ + sigma_ * std::sqrt(1.0 - a * a) * rng.normal();
  }

 private:
  double sigma_ = 0.0, tau_ = 1.0, x_ = 0.0;
};

}  // namespace oscnav::sim
