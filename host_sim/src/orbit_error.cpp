#include "oscnav_sim/orbit_error.hpp"

namespace oscnav::sim {

OrbitError::OrbitError(const GpsParams& p, Rng rng) : p_(p), rng_(rng) {
  const double sig[3] = {p.ephem_sigma_radial_m, p.ephem_sigma_along_m, p.ephem_sigma_cross_m};
  for (auto& sv : err_)
    for (int i = 0; i < 3; ++i) sv[i] = GaussMarkov(sig[i], p.ephem_tau_s, rng_);
}

void OrbitError::step(double dt) {
  for (auto& sv : err_)
    for (auto& g : sv) g.step(dt, rng_);
}

Eigen::Vector3d OrbitError::rac(int prn) const {
  if (!p_.ephem_error_enabled || prn < 0 || prn > 32) return Eigen::Vector3d::Zero();
  return {err_[prn][0].value(), err_[prn][1].value(), err_[prn][2].value()};
}

Eigen::Vector3d OrbitError::ecef_error(int prn, const SatelliteState& s) const {
  const Eigen::Vector3d r = s.pos.normalized();
  const Eigen::Vector3d c = s.pos.cross(s.vel).normalized();
  const Eigen::Vector3d a = c.cross(r);
  const Eigen::Vector3d e = rac(prn);
  return e.x() * r + e.y() * a + e.z() * c;
}

}  // namespace oscnav::sim
