/* WGS-84 helpers for the firmware core (Titterton & Weston ch. 3). */
#ifndef OSCNAV_ON_GEODESY_H
#define OSCNAV_ON_GEODESY_H

#include "oscnav/on_types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ON_C 299792458.0             /* [m/s] speed of light */
#define ON_GM 3.986005e14            /* [m^3/s^2] IS-GPS-200 */
#define ON_OMEGA_E 7.2921151467e-5   /* [rad/s] Earth rate */
#define ON_WGS84_A 6378137.0         /* [m] */
#define ON_WGS84_E2 6.69437999014e-3 /* [-] first eccentricity squared */
#define ON_SECONDS_PER_WEEK 604800.0

/* Geodetic (lat, lon [rad], h [m]) to ECEF [m]. */
void on_geodetic_to_ecef(double lat, double lon, double h, double ecef[3]);
/* Rotation ECEF -> NED at (lat, lon), row-major 3x3. */
void on_ecef_to_ned(double lat, double lon, double c[9]);

/* Local Earth quantities at (lat [rad], h [m]) from one sin/cos pair, in the filter's
 * precision (on_real): they scale the error states and their dynamics (relative precision is
 * what matters there: float's 6e-8 of a radius is 0.4 m of 6,400 km, 6e-8 of a 10 m error);
 * positions themselves stay double (on_geodetic_to_ecef). */
typedef struct {
  on_real sin_lat, cos_lat; /* [-] */
  on_real rm, rn;           /* [m] meridian and transverse radii of curvature plus h */
  on_real g;                /* [m/s^2] normal gravity at h */
} on_local_earth;
void on_local_earth_at(double lat, double h, on_local_earth* e);

/* Earth rate w_ie and transport rate rho [rad/s], NED, for the NED velocity v_ned [m/s]
 * (Titterton & Weston 3.72, 3.87). */
void on_navigation_rates(const on_local_earth* e, const on_real v_ned[3], on_real w_ie[3],
                         on_real rho[3]);

#ifdef __cplusplus
}
#endif

#endif
