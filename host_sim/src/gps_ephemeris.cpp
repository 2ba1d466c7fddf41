#include "oscnav_sim/gps_ephemeris.hpp"

#include <cmath>

#include "oscnav_sim/constants.hpp"

namespace oscnav::sim {

double gps_time_diff(int week_a, double tow_a, int week_b, double tow_b) {
  return (week_a - week_b) * kSecondsPerWeek + (tow_a - tow_b);
}

SatelliteState satellite_state(const GpsEphemeris& eph, int week, double tow) {
  const double a = eph.sqrt_a * eph.sqrt_a;
  const double n = std::sqrt(kGm / (a * a * a)) + eph.delta_n;
  const double tk = gps_time_diff(week, tow, eph.week, eph.toe);
  const double mk = eph.m0 + n * tk;
  // Kepler's equation by Newton iteration (converges to 1e-15 in <= 6 steps for e < 0.03).
  double ek = mk;
  for (int i = 0; i < 10; ++i) {
    const double d = (ek - eph.e * std::sin(ek) - mk) / (1.0 - eph.e * std::cos(ek));
    ek -= d;
    if (std::fabs(d) < 1e-15) break;
  }
  const double se = std::sin(ek), ce = std::cos(ek);
  const double ek_dot = n / (1.0 - eph.e * ce);
  const double root = std::sqrt(1.0 - eph.e * eph.e);
  const double nu = std::atan2(root * se, ce - eph.e);
  const double phi = nu + eph.omega;
  const double s2 = std::sin(2.0 * phi), c2 = std::cos(2.0 * phi);
  const double du = eph.cus * s2 + eph.cuc * c2;
  const double dr = eph.crs * s2 + eph.crc * c2;
  const double di = eph.cis * s2 + eph.cic * c2;
  const double u = phi + du;
  const double r = a * (1.0 - eph.e * ce) + dr;
  const double inc = eph.i0 + di + eph.idot * tk;
  const double nu_dot = ek_dot * root / (1.0 - eph.e * ce);
  const double u_dot = nu_dot * (1.0 + 2.0 * (eph.cus * c2 - eph.cuc * s2));
  const double r_dot = a * eph.e * se * ek_dot + 2.0 * nu_dot * (eph.crs * c2 - eph.crc * s2);
  const double i_dot = eph.idot + 2.0 * nu_dot * (eph.cis * c2 - eph.cic * s2);
  const double xp = r * std::cos(u), yp = r * std::sin(u);
  const double xp_dot = r_dot * std::cos(u) - r * u_dot * std::sin(u);
  const double yp_dot = r_dot * std::sin(u) + r * u_dot * std::cos(u);
  // Corrected longitude of ascending node, Earth-fixed (IS-GPS-200 Table 20-IV).
  const double om = eph.omega0 + (eph.omega_dot - kEarthRate) * tk - kEarthRate * eph.toe;
  const double om_dot = eph.omega_dot - kEarthRate;
  const double co = std::cos(om), so = std::sin(om), ci = std::cos(inc), si = std::sin(inc);

  SatelliteState s;
  s.pos = {xp * co - yp * ci * so, xp * so + yp * ci * co, yp * si};
  s.vel = {xp_dot * co - yp_dot * ci * so + yp * si * so * i_dot - s.pos.y() * om_dot,
           xp_dot * so + yp_dot * ci * co - yp * si * co * i_dot + s.pos.x() * om_dot,
           yp_dot * si + yp * ci * i_dot};
  // SV clock (IS-GPS-200 20.3.3.3.3.1) with the relativistic term F e sqrt(A) sin(E).
  const double tc = gps_time_diff(week, tow, eph.week, eph.toc);
  s.clock_s = eph.af0 + eph.af1 * tc + eph.af2 * tc * tc + kRelativisticF * eph.e * eph.sqrt_a * se;
  s.clock_rate = eph.af1 + 2.0 * eph.af2 * tc + kRelativisticF * eph.e * eph.sqrt_a * ce * ek_dot;
  return s;
}

}  // namespace oscnav::sim
