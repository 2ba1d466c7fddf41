#include "oscnav_sim/geodesy.hpp"

#include <algorithm>
#include <cmath>

#include "oscnav_sim/constants.hpp"

namespace oscnav::sim {

double meridian_radius(const LatitudeTrig& t) {
  const double d = 1.0 - kWgs84E2 * t.s * t.s;
  return kWgs84A * (1.0 - kWgs84E2) / (d * std::sqrt(d));
}

double transverse_radius(const LatitudeTrig& t) {
  return kWgs84A / std::sqrt(1.0 - kWgs84E2 * t.s * t.s);
}

double normal_gravity(const LatitudeTrig& t, double h) {
  // Somigliana surface gravity, then second-order free-air correction.
  constexpr double g_e = 9.7803253359;
  constexpr double k = 0.00193185265241;
  constexpr double m = 0.00344978650684;  // omega^2 a^2 b / GM
  const double s2 = t.s * t.s;
  const double g0 = g_e * (1.0 + k * s2) / std::sqrt(1.0 - kWgs84E2 * s2);
  const double hr = h / kWgs84A;
  return g0 * (1.0 - 2.0 * (1.0 + kWgs84F + m - 2.0 * kWgs84F * s2) * hr + 3.0 * hr * hr);
}

Eigen::Vector3d geodetic_to_ecef(const Geodetic& p) {
  const double n = transverse_radius(p.lat);
  const double cl = std::cos(p.lat);
  return {(n + p.h) * cl * std::cos(p.lon), (n + p.h) * cl * std::sin(p.lon),
          (n * (1.0 - kWgs84E2) + p.h) * std::sin(p.lat)};
}

Geodetic ecef_to_geodetic(const Eigen::Vector3d& r) {
  // Fixed-point iteration on latitude; converges to < 1e-12 rad in a few passes near Earth.
  Geodetic g;
  g.lon = std::atan2(r.y(), r.x());
  const double p = std::hypot(r.x(), r.y());
  double lat = std::atan2(r.z(), p * (1.0 - kWgs84E2));
  double h = 0.0;
  for (int i = 0; i < 10; ++i) {
    const LatitudeTrig t(lat);
    const double n = transverse_radius(t);
    h = p / t.c - n;
    lat = std::atan2(r.z(), p * (1.0 - kWgs84E2 * n / (n + h)));
  }
  g.lat = lat;
  const LatitudeTrig t(lat);
  g.h = p / t.c - transverse_radius(t);
  return g;
}

Eigen::Matrix3d ecef_to_ned_rotation(double lat, double lon) {
  const double sl = std::sin(lat), cl = std::cos(lat);
  const double so = std::sin(lon), co = std::cos(lon);
  Eigen::Matrix3d c;
  c << -sl * co, -sl * so, cl, -so, co, 0.0, -cl * co, -cl * so, -sl;
  return c;
}

Eigen::Vector3d earth_rate_ned(const LatitudeTrig& t) {
  return {kEarthRate * t.c, 0.0, -kEarthRate * t.s};
}

Eigen::Vector3d transport_rate_ned(const LatitudeTrig& t, double h, const Eigen::Vector3d& v) {
  const double rn = transverse_radius(t) + h;
  const double rm = meridian_radius(t) + h;
  return {v.y() / rn, -v.x() / rm, -v.y() * std::tan(t.lat) / rn};
}

Eigen::Vector3d geodetic_rates(const LatitudeTrig& t, double h, const Eigen::Vector3d& v) {
  const double rn = transverse_radius(t) + h;
  const double rm = meridian_radius(t) + h;
  return {v.x() / rm, v.y() / (rn * t.c), -v.z()};
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  const Eigen::Matrix3d k = skew(phi);
  if (a < 1e-8) return Eigen::Matrix3d::Identity() + k + 0.5 * k * k;
  return Eigen::Matrix3d::Identity() + std::sin(a) / a * k + (1.0 - std::cos(a)) / (a * a) * k * k;
}

Eigen::Matrix3d dcm_from_euler(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d euler_from_dcm(const Eigen::Matrix3d& c) {
  return {std::atan2(c(2, 1), c(2, 2)), -std::asin(std::clamp(c(2, 0), -1.0, 1.0)),
          std::atan2(c(1, 0), c(0, 0))};
}

}  // namespace oscnav::sim
