// Physical constants used by the truth simulator (WGS-84 and IS-GPS-200 values).
#pragma once

namespace oscnav::sim {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSpeedOfLight = 299792458.0;           // [m/s] IS-GPS-200 20.3.4.3
constexpr double kGm = 3.986005e14;                     // [m^3/s^2] WGS-84 GM as used by IS-GPS-200
constexpr double kEarthRate = 7.2921151467e-5;          // [rad/s] WGS-84 Earth rotation rate
constexpr double kWgs84A = 6378137.0;                   // [m] semi-major axis
constexpr double kWgs84F = 1.0 / 298.257223563;         // [-] flattening
constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);  // [-] first eccentricity squared
constexpr double kRelativisticF = -4.442807633e-10;     // [s/m^0.5] IS-GPS-200 20.3.3.3.3.1
constexpr double kStandardGravity = 9.80665;            // [m/s^2] one g, for g-sensitivity units
constexpr double kSecondsPerWeek = 604800.0;
constexpr double kLnavFramePeriodS =
    30.0;  // [s] LNAV frame (5 subframes of 6 s), IS-GPS-200 20.3.2
constexpr double kDegToRad = kPi / 180.0;

}  // namespace oscnav::sim
