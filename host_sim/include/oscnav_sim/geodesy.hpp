// WGS-84 geodesy helpers: radii of curvature, normal gravity, ECEF conversions, NED rates.
#pragma once
#include <Eigen/Dense>
#include <cmath>

namespace oscnav::sim {

struct Geodetic {
  double lat = 0.0;  // [rad] geodetic latitude
  double lon = 0.0;  // [rad] longitude
  double h = 0.0;    // [m] height above the ellipsoid
};

// The sine and cosine of a latitude, computed once for the functions below that take it:
// the inertial navigator and the trajectory evaluate radii, rates and gravity at the same
// latitude several times a step. Each function's latitude form computes the same values, so
// both forms give the same results bit for bit.
struct LatitudeTrig {
  explicit LatitudeTrig(double latitude)
      : lat(latitude), s(std::sin(latitude)), c(std::cos(latitude)) {}
  double lat;  // [rad] geodetic latitude
  double s;    // [-] sin(lat)
  double c;    // [-] cos(lat)
};

// Meridian (north) and prime-vertical (east) radii of curvature [m] (Titterton &
// Weston 2.105/2.106).
double meridian_radius(const LatitudeTrig& t);
double transverse_radius(const LatitudeTrig& t);
inline double meridian_radius(double lat) { return meridian_radius(LatitudeTrig(lat)); }
inline double transverse_radius(double lat) { return transverse_radius(LatitudeTrig(lat)); }

// Normal gravity magnitude [m/s^2] at latitude and height (Somigliana with free-air
// correction, Titterton & Weston 3.89/3.91); the NED gravity vector is (0, 0, g).
double normal_gravity(const LatitudeTrig& t, double h);
inline double normal_gravity(double lat, double h) { return normal_gravity(LatitudeTrig(lat), h); }

Eigen::Vector3d geodetic_to_ecef(const Geodetic& p);
Geodetic ecef_to_geodetic(const Eigen::Vector3d& r);

// Rotation ECEF -> local NED at (lat, lon).
Eigen::Matrix3d ecef_to_ned_rotation(double lat, double lon);

// Earth rate in NED [rad/s] and transport rate omega_en in NED [rad/s] (Titterton 3.72), at
// latitude t and height h [m].
Eigen::Vector3d earth_rate_ned(const LatitudeTrig& t);
Eigen::Vector3d transport_rate_ned(const LatitudeTrig& t, double h, const Eigen::Vector3d& v_ned);
inline Eigen::Vector3d earth_rate_ned(double lat) { return earth_rate_ned(LatitudeTrig(lat)); }
inline Eigen::Vector3d transport_rate_ned(const Geodetic& p, const Eigen::Vector3d& v_ned) {
  return transport_rate_ned(LatitudeTrig(p.lat), p.h, v_ned);
}

// Position rates: d(lat)/dt, d(lon)/dt, dh/dt from NED velocity.
Eigen::Vector3d geodetic_rates(const LatitudeTrig& t, double h, const Eigen::Vector3d& v_ned);
inline Eigen::Vector3d geodetic_rates(const Geodetic& p, const Eigen::Vector3d& v_ned) {
  return geodetic_rates(LatitudeTrig(p.lat), p.h, v_ned);
}

// Skew-symmetric cross-product matrix [v x].
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

// Rotation matrix exp([phi x]) for a rotation vector phi [rad] (Rodrigues).
Eigen::Matrix3d rotation_from_vector(const Eigen::Vector3d& phi);

// 3-2-1 Euler angles (roll, pitch, yaw) [rad] <-> body-to-nav DCM.
Eigen::Matrix3d dcm_from_euler(const Eigen::Vector3d& rpy);
Eigen::Vector3d euler_from_dcm(const Eigen::Matrix3d& c_bn);

}  // namespace oscnav::sim
