#include "oscnav_sim/platform_ins.hpp"

#include <cmath>

namespace oscnav::sim {
namespace {
Eigen::Vector3d gravity_ned(const LatitudeTrig& t, double h) {
  return {0.0, 0.0, normal_gravity(t, h)};
}

// The navigation frame's rate w_ie + w_en at a position (latitude t, height h) and velocity
// [rad/s].
Eigen::Vector3d frame_rate_ned(const LatitudeTrig& t, double h, const Eigen::Vector3d& v) {
  return earth_rate_ned(t) + transport_rate_ned(t, h, v);
}

// Rotation vector of a DCM (log map), exact for any angle below pi.
Eigen::Vector3d rotation_vector(const Eigen::Matrix3d& c) {
  const Eigen::AngleAxisd aa(c);
  return aa.angle() * aa.axis();
}
}  // namespace

Eigen::Vector3d true_specific_force_ned(const TrajectorySample& s) {
  const LatitudeTrig t(s.pos.lat);
  return true_specific_force_ned(s, t, FrameRates(t, s.pos.h, s.v_ned));
}

Eigen::Vector3d true_specific_force_ned(const TrajectorySample& s, const LatitudeTrig& t,
                                        const FrameRates& r) {
  const Eigen::Vector3d w = 2.0 * r.w_ie + r.w_en;
  return s.a_ned - gravity_ned(t, s.pos.h) + w.cross(s.v_ned);
}

PlatformIns::PlatformIns(const InsParams& p, const TrajectorySample& truth0, double baro0,
                         double dt, Rng rng)
    : p_(p), dt_(dt), rng_(rng), truth_now_(truth0) {
  nav_.pos = truth0.pos;
  nav_.v = truth0.v_ned;
  Eigen::Vector3d psi0 = Eigen::Vector3d::Zero();
  if (p_.errors_enabled) {
    const double dn = p_.init_pos_sigma_m * rng_.normal();
    const double de = p_.init_pos_sigma_m * rng_.normal();
    nav_.pos.lat += dn / (meridian_radius(truth0.pos.lat) + truth0.pos.h);
    nav_.pos.lon +=
        de / ((transverse_radius(truth0.pos.lat) + truth0.pos.h) * std::cos(truth0.pos.lat));
    nav_.v.x() += p_.init_vel_sigma_mps * rng_.normal();
    nav_.v.y() += p_.init_vel_sigma_mps * rng_.normal();
    psi0 = {p_.level_misalign_sigma * rng_.normal(), p_.level_misalign_sigma * rng_.normal(),
            p_.heading_misalign_sigma * rng_.normal()};
    for (int i = 0; i < 3; ++i) eps_(i) = p_.gyro_bias_sigma * rng_.normal();
    for (int i = 0; i < 3; ++i) mu_(i) = p_.accel_bias_sigma * rng_.normal();
  }
  nav_.pos.h = baro0;  // the vertical channel is initialised from the altimeter
  // Platform attitude phi = psi + dtheta (psi-angle relation, Benson 1975).
  const Eigen::Vector3d dtheta = {(nav_.pos.lon - truth0.pos.lon) * std::cos(truth0.pos.lat),
                                  -(nav_.pos.lat - truth0.pos.lat),
                                  -(nav_.pos.lon - truth0.pos.lon) * std::sin(truth0.pos.lat)};
  c_pn_ = rotation_from_vector(psi0 + dtheta);
  baro_now_ = baro0;
  ind_.baro_alt = baro0;
  const LatitudeTrig t0(truth0.pos.lat);
  const FrameRates r0(t0, truth0.pos.h, truth0.v_ned);
  w_in_now_ = r0.w_ie + r0.w_en;
  ind_.f_platform = sense(truth0, t0, r0);
  update_attitude_output(truth0);
}

Eigen::Vector3d PlatformIns::sense(const TrajectorySample& truth, const LatitudeTrig& t,
                                   const FrameRates& r) {
  Eigen::Vector3d f = c_pn_.transpose() * true_specific_force_ned(truth, t, r) + mu_;
  // Drawn even at zero PSD: the stream it shares with the gyro random walk then stays the same
  // when one of them is switched off (common random numbers, oscnav_tools.budget).
  if (p_.errors_enabled) {
    const double s = std::sqrt(p_.accel_white_psd / dt_);
    for (int i = 0; i < 3; ++i) f(i) += s * rng_.normal();
  }
  return f;
}

PlatformIns::NavState PlatformIns::derivative(const NavState& x, const LatitudeTrig& t,
                                              const Eigen::Vector3d& f, double baro) const {
  const Eigen::Vector3d w_ie = earth_rate_ned(t);
  const Eigen::Vector3d w_en = transport_rate_ned(t, x.pos.h, x.v);
  const double e = x.pos.h - baro;  // baro loop error
  NavState d;
  d.v = f + gravity_ned(t, x.pos.h) - (2.0 * w_ie + w_en).cross(x.v);
  d.v.z() += p_.baro_k2 * e;
  const Eigen::Vector3d r = geodetic_rates(t, x.pos.h, x.v);
  d.pos = {r.x(), r.y(), r.z() - p_.baro_k1 * e};
  return d;
}

void PlatformIns::step(const TrajectorySample& truth_next, double baro_next) {
  // Platform: commanded rate from indicated navigation, extrapolated to mid-step (Adams-
  // Bashforth 2 on the command history), plus drift; the true NED frame turns at w_in (true,
  // mid-step). C_pn(k+1) = exp(-[w_in dt]) C_pn(k) exp([w_ip dt]).
  const LatitudeTrig nav_trig(nav_.pos.lat), next_trig(truth_next.pos.lat);
  const Eigen::Vector3d w_cmd = frame_rate_ned(nav_trig, nav_.pos.h, nav_.v);
  const Eigen::Vector3d w_cmd_mid = has_prev_cmd_ ? 1.5 * w_cmd - 0.5 * prev_cmd_ : w_cmd;
  prev_cmd_ = w_cmd;
  has_prev_cmd_ = true;
  const FrameRates r_next(next_trig, truth_next.pos.h, truth_next.v_ned);
  const Eigen::Vector3d w_in_next = r_next.w_ie + r_next.w_en;
  const Eigen::Vector3d w_in = 0.5 * (w_in_now_ + w_in_next);
  c_pn_ =
      rotation_from_vector(-w_in * dt_) * c_pn_ * rotation_from_vector((w_cmd_mid + eps_) * dt_);
  if (p_.errors_enabled) {  // drawn even at zero q (see sense())
    const double s = std::sqrt(p_.gyro_rw_q * dt_);
    for (int i = 0; i < 3; ++i) eps_(i) += s * rng_.normal();
  }
  const Eigen::Vector3d f_now = ind_.f_platform;
  const Eigen::Vector3d f_next = sense(truth_next, next_trig, r_next);

  // Heun (trapezoidal predictor-corrector) on position and velocity.
  const NavState k1 = derivative(nav_, nav_trig, f_now, baro_now_);
  NavState pred;
  pred.pos = {nav_.pos.lat + dt_ * k1.pos.lat, nav_.pos.lon + dt_ * k1.pos.lon,
              nav_.pos.h + dt_ * k1.pos.h};
  pred.v = nav_.v + dt_ * k1.v;
  const NavState k2 = derivative(pred, LatitudeTrig(pred.pos.lat), f_next, baro_next);
  nav_.pos.lat += 0.5 * dt_ * (k1.pos.lat + k2.pos.lat);
  nav_.pos.lon += 0.5 * dt_ * (k1.pos.lon + k2.pos.lon);
  nav_.pos.h += 0.5 * dt_ * (k1.pos.h + k2.pos.h);
  nav_.v += 0.5 * dt_ * (k1.v + k2.v);

  baro_now_ = baro_next;
  truth_now_ = truth_next;
  w_in_now_ = w_in_next;
  ind_.f_platform = f_next;
  ind_.omega_cmd = w_cmd_mid;
  ind_.baro_alt = baro_next;
  update_attitude_output(truth_next);
}

void PlatformIns::update_attitude_output(const TrajectorySample& truth) {
  ind_.pos = nav_.pos;
  ind_.v_ned = nav_.v;
  // Gimbal read-out: body attitude relative to the platform, taken as relative to NED.
  const Eigen::Matrix3d c_bp = c_pn_.transpose() * dcm_from_euler(truth.attitude);
  ind_.attitude = euler_from_dcm(c_bp);
}

InsErrorVector PlatformIns::errors(const TrajectorySample& truth, double baro_error) const {
  InsErrorVector e;
  const double dlat = nav_.pos.lat - truth.pos.lat;
  const double dlon = nav_.pos.lon - truth.pos.lon;
  const double cl = std::cos(truth.pos.lat);
  e(kErrPosN) = dlat * (meridian_radius(truth.pos.lat) + truth.pos.h);
  e(kErrPosE) = dlon * (transverse_radius(truth.pos.lat) + truth.pos.h) * cl;
  e(kErrAlt) = nav_.pos.h - truth.pos.h;
  e.segment<3>(kErrVel) = nav_.v - truth.v_ned;
  const Eigen::Vector3d dtheta = {dlon * cl, -dlat, -dlon * std::sin(truth.pos.lat)};
  e.segment<3>(kErrPsi) = rotation_vector(c_pn_) - dtheta;
  e(kErrBaro) = baro_error;
  e.segment<3>(kErrGyro) = eps_;
  e.segment<3>(kErrAccel) = mu_;
  return e;
}

}  // namespace oscnav::sim
