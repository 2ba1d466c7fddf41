#include "oscnav_sim/gnss_receiver.hpp"

#include <algorithm>
#include <cmath>

#include "oscnav_sim/constants.hpp"

namespace oscnav::sim {

GnssReceiver::GnssReceiver(const GpsParams& p, std::vector<GpsEphemeris> ephemerides, Rng rng)
    : p_(p),
      eph_(std::move(ephemerides)),
      rng_(rng),
      orbit_(p, rng_.fork(1)),
      signal_(p, rng_.fork(2)) {
  // Each satellite's L1/L2 group delay T_GD (broadcast exactly; IS-GPS-200 20.3.3.3.3.2),
  // normal with the configured spread, held to the 8-bit field's +-59.6 ns.
  Rng tgd = rng_.fork(3);
  for (GpsEphemeris& e : eph_) e.tgd = std::clamp(p_.tgd_sigma_s * tgd.normal(), -5.9e-8, 5.9e-8);
}

void GnssReceiver::gps_time(double t, int& week, double& tow) const {
  tow = p_.tow0_s + t;
  week = p_.gps_week;
  while (tow >= kSecondsPerWeek) {
    tow -= kSecondsPerWeek;
    ++week;
  }
}

void GnssReceiver::advance_errors_to(double t) {
  const double dt = t - t_errors_;
  if (dt <= 0.0) return;
  orbit_.step(dt);
  signal_.step(dt);
  t_errors_ = t;
}

SatelliteState GnssReceiver::truth_state(const GpsEphemeris& e, int week, double tow) const {
  SatelliteState s = satellite_state(e, week, tow);
  s.pos += orbit_.ecef_error(e.prn, s);
  return s;
}

double GnssReceiver::range_at(const GpsEphemeris& e, int week, double tow,
                              const Eigen::Vector3d& r_user, double& tau, SatelliteState* tx_state,
                              bool truth_orbit) const {
  tau = 0.075;
  double rho = 0.0;
  SatelliteState s;
  for (int i = 0; i < 5; ++i) {  // light-time fixed point: converges to < 1 um in 3 passes
    s = truth_orbit ? truth_state(e, week, tow - tau) : satellite_state(e, week, tow - tau);
    const double a = kEarthRate * tau;  // Earth rotation during transit (Sagnac)
    const Eigen::Vector3d rot(std::cos(a) * s.pos.x() + std::sin(a) * s.pos.y(),
                              -std::sin(a) * s.pos.x() + std::cos(a) * s.pos.y(), s.pos.z());
    rho = (rot - r_user).norm();
    tau = rho / kSpeedOfLight;
  }
  if (tx_state) *tx_state = s;
  return rho;
}

MeasurementEpoch GnssReceiver::measure(double t, const UserKinematics& user, double clock_phase_s,
                                       double clock_freq_avg) {
  advance_errors_to(t);
  MeasurementEpoch m;
  m.t = t;
  int week = 0;
  double tow = 0.0;
  gps_time(t, week, tow);
  m.rx_week = week;
  m.rx_tow = tow + clock_phase_s;
  if (m.rx_tow < 0.0) {
    m.rx_tow += kSecondsPerWeek;
    --m.rx_week;
  } else if (m.rx_tow >= kSecondsPerWeek) {
    m.rx_tow -= kSecondsPerWeek;
    ++m.rx_week;
  }

  const Eigen::Vector3d r_user = geodetic_to_ecef(user.pos);
  const Eigen::Matrix3d c_en = ecef_to_ned_rotation(user.pos.lat, user.pos.lon);
  const Eigen::Vector3d v_ecef = c_en.transpose() * user.v_ned;
  constexpr double kDt = 0.01;  // [s] half-interval of the range-rate central difference
  for (const GpsEphemeris& e : eph_) {
    double tau = 0.0;
    SatelliteState tx;
    const double rho = range_at(e, week, tow, r_user, tau, &tx);
    const double a = kEarthRate * tau;
    const Eigen::Vector3d rot(std::cos(a) * tx.pos.x() + std::sin(a) * tx.pos.y(),
                              -std::sin(a) * tx.pos.x() + std::cos(a) * tx.pos.y(), tx.pos.z());
    const Eigen::Vector3d los_ned = c_en * (rot - r_user) / rho;
    const double elev = std::asin(std::clamp(-los_ned.z(), -1.0, 1.0));
    if (elev < p_.mask_rad) continue;  // below the mask: no range rate needed
    double tau_p = 0.0, tau_m = 0.0;
    // Central difference of the full light-time range (the receiver's velocity is constant
    // to second order over +-10 ms, and the quadratic terms cancel in the difference).
    const double rho_p = range_at(e, week, tow + kDt, r_user + v_ecef * kDt, tau_p, nullptr);
    const double rho_m = range_at(e, week, tow - kDt, r_user - v_ecef * kDt, tau_m, nullptr);

    ChannelMeasurement ch;
    ch.prn = e.prn;
    ch.elevation = elev;
    ch.azimuth = std::atan2(los_ned.y(), los_ned.x());
    ch.range = rho;
    ch.range_rate = (rho_p - rho_m) / (2.0 * kDt);
    double tau_b = 0.0;
    ch.broadcast_range = range_at(e, week, tow, r_user, tau_b, nullptr, false);
    // The L1 C/A signal leaves T_GD early relative to the L1/L2 clock af0.. describes:
    // (dt_SV)_L1 = dt_SV - T_GD.
    ch.sv_clock_m = kSpeedOfLight * (tx.clock_s - e.tgd);
    ch.sv_clock_rate_mps = kSpeedOfLight * tx.clock_rate;
    ch.err = signal_.sample(e.prn, elev);
    ch.pr = signal_.quantize_pr(rho + kSpeedOfLight * clock_phase_s - ch.sv_clock_m +
                                ch.err.pr_total());
    ch.prr = signal_.quantize_prr(ch.range_rate + kSpeedOfLight * (clock_freq_avg - tx.clock_rate) +
                                  ch.err.prr_total());
    m.channels.push_back(ch);
  }
  // A 12-channel receiver: keep the highest 12.
  std::sort(m.channels.begin(), m.channels.end(),
            [](const ChannelMeasurement& a, const ChannelMeasurement& b) {
              return a.elevation > b.elevation;
            });
  if (m.channels.size() > 12) m.channels.resize(12);
  return m;
}

}  // namespace oscnav::sim
