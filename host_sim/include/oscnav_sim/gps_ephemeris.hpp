// GPS broadcast ephemeris (IS-GPS-200 LNAV Keplerian set) and the user algorithm for
// satellite position, velocity and clock (IS-GPS-200 Table 20-IV, 20.3.3.3.3.1).
#pragma once
#include <Eigen/Dense>

namespace oscnav::sim {

struct GpsEphemeris {
  int prn = 0;
  int health = 0;
  int week = 0;  // full GPS week of toe
  int iode = 0;
  double toe = 0.0, toc = 0.0;                        // [s of week]
  double sqrt_a = 0.0, e = 0.0, i0 = 0.0;             // [m^0.5, -, rad]
  double omega0 = 0.0, omega = 0.0, m0 = 0.0;         // [rad]
  double delta_n = 0.0, idot = 0.0, omega_dot = 0.0;  // [rad/s]
  double cuc = 0.0, cus = 0.0, crc = 0.0, crs = 0.0, cic = 0.0, cis = 0.0;
  double af0 = 0.0, af1 = 0.0, af2 = 0.0, tgd = 0.0;  // [s, s/s, s/s^2, s]
};

struct SatelliteState {
  Eigen::Vector3d pos;      // [m] ECEF at the evaluation time (WGS-84, Earth-fixed at that time)
  Eigen::Vector3d vel;      // [m/s] ECEF velocity (Earth-fixed frame)
  double clock_s = 0.0;     // [s] SV clock offset incl. relativistic term (not tgd)
  double clock_rate = 0.0;  // [s/s] SV clock drift incl. relativistic rate
};

// Seconds from (week_b, tow_b) to (week_a, tow_a).
double gps_time_diff(int week_a, double tow_a, int week_b, double tow_b);

// State at GPS time (week, tow), the signal transmit time.
SatelliteState satellite_state(const GpsEphemeris& eph, int week, double tow);

}  // namespace oscnav::sim
