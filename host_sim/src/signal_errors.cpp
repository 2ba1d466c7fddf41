#include "oscnav_sim/signal_errors.hpp"

#include <cmath>

#include "oscnav_sim/constants.hpp"

namespace oscnav::sim {

SignalErrors::SignalErrors(const GpsParams& p, Rng rng) : p_(p), rng_(rng) {
  for (int i = 0; i < 33; ++i) {
    sv_clock_[i] = GaussMarkov(p.sv_clock_sigma_m, p.sv_clock_tau_s, rng_);
    mp_pr_[i] = GaussMarkov(p.multipath_sigma_m, p.multipath_tau_s, rng_);
    mp_prr_[i] = GaussMarkov(p.multipath_sigma_mps, p.multipath_tau_s, rng_);
  }
  iono_ = GaussMarkov(p.iono_vertical_sigma_m, p.iono_tau_s, rng_);
  tropo_ = GaussMarkov(p.tropo_zenith_sigma_m, p.tropo_tau_s, rng_);
}

void SignalErrors::step(double dt) {
  for (int i = 0; i < 33; ++i) {
    sv_clock_[i].step(dt, rng_);
    mp_pr_[i].step(dt, rng_);
    mp_prr_[i].step(dt, rng_);
  }
  iono_.step(dt, rng_);
  tropo_.step(dt, rng_);
}

double SignalErrors::iono_obliquity(double elev) {
  const double e_sc = elev / kPi;  // semicircles
  const double d = 0.53 - e_sc;
  return 1.0 + 16.0 * d * d * d;
}

double SignalErrors::tropo_mapping(double elev) {
  const double s = std::sin(elev);
  return 1.001 / std::sqrt(0.002001 + s * s);
}

SignalErrorSample SignalErrors::sample(int prn, double elev) {
  SignalErrorSample s;
  if (p_.sv_clock_enabled) s.sv_clock_m = sv_clock_[prn].value();
  if (p_.iono_enabled) s.iono_m = iono_.value() * iono_obliquity(elev);
  if (p_.tropo_enabled) s.tropo_m = tropo_.value() * tropo_mapping(elev);
  if (p_.multipath_enabled) {
    s.multipath_m = mp_pr_[prn].value();
    s.multipath_mps = mp_prr_[prn].value();
  }
  // The noise is drawn whether or not it is enabled: the stream it shares with the correlated
  // errors then stays the same, so switching one source off leaves every other source's
  // realisation as it was (common random numbers for the error budget, oscnav_tools.budget).
  const double n_pr = rng_.normal(), n_prr = rng_.normal();
  if (p_.noise_enabled) {
    s.noise_m = p_.noise_pr_sigma_m * n_pr;
    s.noise_mps = p_.noise_prr_sigma_mps * n_prr;
  }
  return s;
}

double SignalErrors::quantize_pr(double pr) const {
  return p_.quantization_enabled ? std::round(pr / p_.quant_pr_lsb_m) * p_.quant_pr_lsb_m : pr;
}
double SignalErrors::quantize_prr(double prr) const {
  return p_.quantization_enabled ? std::round(prr / p_.quant_prr_lsb_mps) * p_.quant_prr_lsb_mps
                                 : prr;
}

}  // namespace oscnav::sim
