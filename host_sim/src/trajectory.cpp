#include "oscnav_sim/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "oscnav_sim/constants.hpp"

namespace oscnav::sim {
namespace {
double smoothstep(double x) { return x * x * (3.0 - 2.0 * x); }
double smoothstep_rate(double x) { return 6.0 * x * (1.0 - x); }
double smoothstep_integral(double x) { return x * x * x * (1.0 - 0.5 * x); }  // int_0^x S
}  // namespace

// u(t) in segment k: u_prev + (u_new - u_prev) S((t - t0)/ramp) during the ramp, then u_new.
double Trajectory::Profile::value(double t) const {
  const size_t k = static_cast<size_t>(std::upper_bound(t0.begin(), t0.end(), t) - t0.begin()) - 1;
  const double x = std::clamp((t - t0[k]) / ramp, 0.0, 1.0);
  return u_prev[k] + (u_new[k] - u_prev[k]) * smoothstep(x);
}

double Trajectory::Profile::rate(double t) const {
  const size_t k = static_cast<size_t>(std::upper_bound(t0.begin(), t0.end(), t) - t0.begin()) - 1;
  const double x = (t - t0[k]) / ramp;
  if (x >= 1.0) return 0.0;
  return (u_new[k] - u_prev[k]) * smoothstep_rate(x) / ramp;
}

double Trajectory::Profile::integral(double t) const {
  const size_t k = static_cast<size_t>(std::upper_bound(t0.begin(), t0.end(), t) - t0.begin()) - 1;
  const double dt = t - t0[k];
  const double du = u_new[k] - u_prev[k];
  if (dt <= ramp) return int0[k] + u_prev[k] * dt + du * ramp * smoothstep_integral(dt / ramp);
  return int0[k] + u_prev[k] * dt + du * ramp * 0.5 + du * (dt - ramp);
}

void Trajectory::build_profile(Profile& pr, double (*get)(const TrajectorySegment&)) {
  pr.ramp = p_.ramp_s;
  double t = 0.0, u = 0.0, integ = 0.0;
  for (const TrajectorySegment& seg : p_.segments) {
    pr.t0.push_back(t);
    pr.u_prev.push_back(u);
    pr.u_new.push_back(get(seg));
    pr.int0.push_back(integ);
    t += seg.duration_s;
    integ = pr.integral(t);  // end of this segment (t0 holds segments 0..k only)
    u = get(seg);
  }
  // A final segment beyond the schedule holds the last command (so t > total is defined).
  pr.t0.push_back(t);
  pr.u_prev.push_back(u);
  pr.u_new.push_back(u);
  pr.int0.push_back(integ);
}

Trajectory::Trajectory(const TrajectoryParams& p) : p_(p) {
  build_profile(accel_, [](const TrajectorySegment& s) { return s.accel_mps2; });
  build_profile(turn_, [](const TrajectorySegment& s) { return s.turn_rate_rad_s; });
  build_profile(climb_, [](const TrajectorySegment& s) { return s.climb_rate_mps; });
  double t = 0.0;
  for (const TrajectorySegment& seg : p_.segments) {
    seg_start_.push_back(t);
    t += seg.duration_s;
  }
  total_ = t;
  s_.pos = {p_.lat0, p_.lon0, p_.h0};
  evaluate(0.0, s_);
}

Eigen::Vector3d Trajectory::velocity(double t) const {
  const double v = accel_.integral(t);
  const double psi = p_.heading0 + turn_.integral(t);
  return {v * std::cos(psi), v * std::sin(psi), -climb_.value(t)};
}

void Trajectory::evaluate(double t, TrajectorySample& s) const {
  s.t = t;
  s.along_accel = accel_.value(t);
  s.speed = accel_.integral(t);
  s.turn_rate = turn_.value(t);
  s.heading = p_.heading0 + turn_.integral(t);
  s.climb_rate = climb_.value(t);
  const double c = std::cos(s.heading), sn = std::sin(s.heading);
  s.v_ned = {s.speed * c, s.speed * sn, -s.climb_rate};
  // d/dt of (V cos psi, V sin psi, -climb): along-track plus centripetal terms.
  s.a_ned = {s.along_accel * c - s.speed * s.turn_rate * sn,
             s.along_accel * sn + s.speed * s.turn_rate * c, -climb_.rate(t)};
  const double g = normal_gravity(s.pos.lat, s.pos.h);
  const size_t k = static_cast<size_t>(std::upper_bound(seg_start_.begin(), seg_start_.end(), t) -
                                       seg_start_.begin());
  const TrajectorySegment& seg =
      (k == 0) ? p_.segments.front() : p_.segments[std::min(k - 1, p_.segments.size() - 1)];
  s.phase = seg.phase;
  if (seg.level_attitude)  // held level: the specific force leaves the body z axis
    s.attitude = {0.0, 0.0, s.heading};
  else  // coordinated: bank for the turn, pitch for the acceleration
    s.attitude = {std::atan2(s.speed * s.turn_rate, g), -std::atan2(s.along_accel, g), s.heading};
}

const TrajectorySample& Trajectory::advance_to(double t) {
  // RK4 on (lat, lon, h) with the closed-form velocity, sub-stepped at <= 0.05 s.
  const double t_start = s_.t;
  const int n = std::max(1, static_cast<int>(std::ceil((t - t_start) / 0.05 - 1e-9)));
  const double h = (t - t_start) / n;
  for (int i = 0; i < n; ++i) {
    const double ta = t_start + i * h;
    const Geodetic p0 = s_.pos;
    auto add = [](const Geodetic& p, const Eigen::Vector3d& d, double k) {
      return Geodetic{p.lat + k * d.x(), p.lon + k * d.y(), p.h + k * d.z()};
    };
    const Eigen::Vector3d v_mid = velocity(ta + 0.5 * h);  // k2 and k3 share it
    // At the first sub-step ta is s_.t, whose velocity evaluate() has computed with the same
    // expressions as velocity().
    const Eigen::Vector3d k1 = geodetic_rates(p0, i == 0 ? s_.v_ned : velocity(ta));
    const Eigen::Vector3d k2 = geodetic_rates(add(p0, k1, 0.5 * h), v_mid);
    const Eigen::Vector3d k3 = geodetic_rates(add(p0, k2, 0.5 * h), v_mid);
    const Eigen::Vector3d k4 = geodetic_rates(add(p0, k3, h), velocity(ta + h));
    s_.pos = add(p0, (k1 + 2.0 * k2 + 2.0 * k3 + k4) / 6.0, h);
  }
  evaluate(t, s_);
  return s_;
}

}  // namespace oscnav::sim
