#include "oscnav/on_geodesy.h"

#include <math.h>

#include "on_real_math.h"

static double transverse_radius(double lat) {
  const double s = sin(lat);
  return ON_WGS84_A / sqrt(1.0 - ON_WGS84_E2 * s * s);
}

static on_real gravity_from_s2(on_real s2, on_real h) {
  /* Somigliana with free-air correction (Titterton & Weston 3.89/3.91). */
  const on_real e2 = (on_real)ON_WGS84_E2;
  const on_real g0 = ON_R(9.7803253359) * (ON_R(1.0) + ON_R(0.00193185265241) * s2) /
                     on_sqrt_r(ON_R(1.0) - e2 * s2);
  const on_real f = ON_R(1.0) / ON_R(298.257223563);
  const on_real hr = h / (on_real)ON_WGS84_A;
  return g0 * (ON_R(1.0) -
               ON_R(2.0) * (ON_R(1.0) + f + ON_R(0.00344978650684) - ON_R(2.0) * f * s2) * hr +
               ON_R(3.0) * hr * hr);
}

void on_local_earth_at(double lat, double h, on_local_earth* e) {
  const on_real s = on_sin_r((on_real)lat);
  const on_real d = ON_R(1.0) - (on_real)ON_WGS84_E2 * s * s;
  const on_real sd = on_sqrt_r(d);
  e->sin_lat = s;
  e->cos_lat = on_cos_r((on_real)lat);
  e->rm = (on_real)ON_WGS84_A * (ON_R(1.0) - (on_real)ON_WGS84_E2) / (d * sd) + (on_real)h;
  e->rn = (on_real)ON_WGS84_A / sd + (on_real)h;
  e->g = gravity_from_s2(s * s, (on_real)h);
}

void on_navigation_rates(const on_local_earth* e, const on_real v_ned[3], on_real w_ie[3],
                         on_real rho[3]) {
  w_ie[0] = (on_real)ON_OMEGA_E * e->cos_lat;
  w_ie[1] = ON_R(0.0);
  w_ie[2] = -(on_real)ON_OMEGA_E * e->sin_lat;
  rho[0] = v_ned[1] / e->rn;
  rho[1] = -v_ned[0] / e->rm;
  rho[2] = -v_ned[1] * e->sin_lat / (e->cos_lat * e->rn);
}

void on_geodetic_to_ecef(double lat, double lon, double h, double ecef[3]) {
  const double n = transverse_radius(lat);
  const double cl = cos(lat);
  ecef[0] = (n + h) * cl * cos(lon);
  ecef[1] = (n + h) * cl * sin(lon);
  ecef[2] = (n * (1.0 - ON_WGS84_E2) + h) * sin(lat);
}

void on_ecef_to_ned(double lat, double lon, double c[9]) {
  const double sl = sin(lat), cl = cos(lat), so = sin(lon), co = cos(lon);
  c[0] = -sl * co;
  c[1] = -sl * so;
  c[2] = cl;
  c[3] = -so;
  c[4] = co;
  c[5] = 0.0;
  c[6] = -cl * co;
  c[7] = -cl * so;
  c[8] = -sl;
}
