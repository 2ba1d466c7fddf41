#include "oscnav_sim/baro.hpp"

namespace oscnav::sim {

BaroAltimeter::BaroAltimeter(const BaroParams& p, Rng rng) : p_(p), rng_(rng) {
  bias_ = GaussMarkov(p.markov_sigma_m, p.tau_s, rng_);
  last_error_ = bias();
}

double BaroAltimeter::read(double h_true, double dt) {
  if (!p_.enabled) {
    last_error_ = 0.0;
    return h_true;
  }
  if (dt > 0.0) bias_.step(dt, rng_);
  last_error_ = bias_.value() + p_.white_sigma_m * rng_.normal();
  return h_true + last_error_;
}

}  // namespace oscnav::sim
