#include "oscnav/on_ephemeris.h"

#include <math.h>

#include "oscnav/on_geodesy.h"

#define ON_REL_F (-4.442807633e-10) /* [s/m^0.5] IS-GPS-200 20.3.3.3.3.1 */

static int finite_all(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* |v| <= lim for each of n values. */
static int within(const double* v, const double* lim, int n) {
  for (int i = 0; i < n; ++i)
    if (!(fabs(v[i]) <= lim[i])) return 0;
  return 1;
}

#define ON_PI 3.14159265358979323846

on_status on_ephemeris_check(const on_ephemeris* e) {
  if (!e) return ON_ERR_NULL;
  const double v[] = {e->toe, e->toc,     e->sqrt_a, e->e,         e->i0,  e->omega0, e->omega,
                      e->m0,  e->delta_n, e->idot,   e->omega_dot, e->cuc, e->cus,    e->cic,
                      e->cis, e->crc,     e->crs,    e->af0,       e->af1, e->af2,    e->tgd};
  if (!finite_all(v, (int)(sizeof v / sizeof v[0]))) return ON_ERR_BAD_EPHEMERIS;
  if (e->prn < 1 || e->prn > ON_MAX_SV) return ON_ERR_BAD_EPHEMERIS;
  if (e->week < 0 || e->week > 9999) return ON_ERR_BAD_EPHEMERIS;
  if (e->health < 0 || e->health > 63) return ON_ERR_BAD_EPHEMERIS;             /* 6-bit summary */
  if (!(e->sqrt_a > 5000.0 && e->sqrt_a < 5400.0)) return ON_ERR_BAD_EPHEMERIS; /* ~20200 km */
  if (!(e->e >= 0.0 && e->e < 0.05)) return ON_ERR_BAD_EPHEMERIS;               /* GPS: e <= 0.03 */
  if (!(e->toe >= 0.0 && e->toe < ON_SECONDS_PER_WEEK)) return ON_ERR_BAD_EPHEMERIS;
  if (!(e->toc >= 0.0 && e->toc < ON_SECONDS_PER_WEEK)) return ON_ERR_BAD_EPHEMERIS;
  /* Every other element within the range its LNAV field can carry (IS-GPS-200 Tables 20-I
   * and 20-III: bits x scale factor), so no accepted ephemeris makes the orbit or the clock
   * absurd: angles +-1 semicircle; delta_n 16 bits x 2^-43 sc/s; IDOT 14 x 2^-43 sc/s;
   * OMEGADOT 24 x 2^-43 sc/s; Cuc..Cis 16 x 2^-29 rad; Crc, Crs 16 x 2^-5 m; af0 22 x 2^-31 s;
   * af1 16 x 2^-43; af2 8 x 2^-55; T_GD 8 x 2^-31 s. Inclination is also held to a GPS orbit
   * (0.8..1.2 rad, nominal 55 deg). */
  const double sc = ON_PI; /* [rad] one semicircle */
  const double lim_v[] = {e->i0,        e->omega0, e->omega, e->m0,  e->delta_n, e->idot,
                          e->omega_dot, e->cuc,    e->cus,   e->cic, e->cis,     e->crc,
                          e->crs,       e->af0,    e->af1,   e->af2, e->tgd};
  const double lim[] = {sc,
                        sc,
                        sc,
                        sc,
                        32768.0 * 0x1p-43 * sc,
                        8192.0 * 0x1p-43 * sc,
                        8388608.0 * 0x1p-43 * sc,
                        32768.0 * 0x1p-29,
                        32768.0 * 0x1p-29,
                        32768.0 * 0x1p-29,
                        32768.0 * 0x1p-29,
                        32768.0 * 0x1p-5,
                        32768.0 * 0x1p-5,
                        2097152.0 * 0x1p-31,
                        32768.0 * 0x1p-43,
                        128.0 * 0x1p-55,
                        128.0 * 0x1p-31};
  if (!within(lim_v, lim, (int)(sizeof lim / sizeof lim[0]))) return ON_ERR_BAD_EPHEMERIS;
  if (!(e->i0 > 0.8 && e->i0 < 1.2)) return ON_ERR_BAD_EPHEMERIS;
  return ON_OK;
}

/* sin and cos of a small angle |d| <= 0.06 rad by their series to d^9 / d^10 (the first omitted
 * term below 3e-22): the corrections of Kepler's iteration, the harmonic corrections. */
static void sin_cos_small(double d, double* s, double* c) {
  const double d2 = d * d;
  *s = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0 * (1.0 - d2 / 72.0))));
  *c = 1.0 -
       d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0 * (1.0 - d2 / 90.0))));
}

/* Kepler's equation M = E - e sin E (IS-GPS-200 Table 20-IV) for e < 0.05: the first Newton step
 * from E = M in closed form, then Newton steps that carry sin E and cos E along by angle addition
 * (no transcendental call after sin M, cos M); quadratic convergence, 1e-15 rad in <= 4 steps. */
/* Newton steps on Kepler's equation from E = *e_k (with its sine and cosine), sin E and cos E
 * carried by angle addition; stops below 1e-15 rad (at most 8 steps). */
static void kepler_newton(double mk, double e, double* e_k, double* se, double* ce) {
  double sine = *se, cose = *ce, ek = *e_k;
  for (int i = 0; i < 8; ++i) {
    const double d = (ek - e * sine - mk) / (1.0 - e * cose);
    double s = 0.0, c = 0.0;
    sin_cos_small(d, &s, &c); /* E - d: sin(E - d) = sin E cos d - cos E sin d */
    const double sn = sine * c - cose * s;
    cose = cose * c + sine * s;
    sine = sn;
    ek -= d;
    if (fabs(d) < 1e-15) break;
  }
  *e_k = ek, *se = sine, *ce = cose;
}

static void kepler(double mk, double e, double* e_k, double* se, double* ce) {
  const double sm = sin(mk), cm = cos(mk);
  const double d = -e * sm / (1.0 - e * cm); /* E0 - M, |d| <= e / (1 - e) */
  double s = 0.0, c = 0.0;
  sin_cos_small(-d, &s, &c);
  *se = sm * c + cm * s, *ce = cm * c - sm * s, *e_k = mk - d;
  kepler_newton(mk, e, e_k, se, ce);
}

/* The orbit at (week, tow): semi-major axis, mean motion, time from toe and from toc, and the
 * eccentric anomaly's sine and cosine (IS-GPS-200 Table 20-IV). */
typedef struct {
  double a, n;   /* [m], [rad/s] */
  double tk, tc; /* [s] from toe, from toc */
  double ek;     /* [rad] eccentric anomaly E */
  double se, ce; /* [-] sin E, cos E */
} orbit_time;

static on_status orbit_times(const on_ephemeris* eph, int32_t week, double tow, orbit_time* o) {
  o->tk = (double)(week - eph->week) * ON_SECONDS_PER_WEEK + (tow - eph->toe);
  if (fabs(o->tk) > ON_EPH_MAX_AGE_S) return ON_ERR_EPHEMERIS_STALE;
  o->tc = (double)(week - eph->week) * ON_SECONDS_PER_WEEK + (tow - eph->toc);
  return ON_OK;
}

static on_status orbit_at(const on_ephemeris* eph, int32_t week, double tow, orbit_time* o) {
  o->a = eph->sqrt_a * eph->sqrt_a;
  o->n = sqrt(ON_GM / (o->a * o->a * o->a)) + eph->delta_n;
  const on_status st = orbit_times(eph, week, tow, o);
  if (st != ON_OK) return st;
  kepler(eph->m0 + o->n * o->tk, eph->e, &o->ek, &o->se, &o->ce);
  return ON_OK;
}

/* The SV clock offset [s] (polynomial, relativistic term; (dt_SV)_L1 = dt_SV - T_GD for an L1
 * C/A user, IS-GPS-200 20.3.3.3.3.1-2). */
static double sv_clock(const on_ephemeris* eph, const orbit_time* o) {
  return eph->af0 + eph->af1 * o->tc + eph->af2 * o->tc * o->tc +
         ON_REL_F * eph->e * eph->sqrt_a * o->se - eph->tgd;
}

on_status on_sat_clock_at(const on_ephemeris* eph, int32_t week, double tow, double* clock_s) {
  if (!eph || !clock_s) return ON_ERR_NULL;
  orbit_time o;
  const on_status st = orbit_at(eph, week, tow, &o);
  if (st != ON_OK) return st;
  *clock_s = sv_clock(eph, &o);
  return ON_OK;
}

/* ECEF position and velocity from the orbit plane (IS-GPS-200 Table 20-IV): the argument of
 * latitude's sine and cosine from sin/cos(nu) and sin/cos(omega) by angle addition, sin 2 phi and
 * cos 2 phi by the double-angle formulas, the harmonic correction du by the small-angle series. */
static void state_from_orbit(const on_ephemeris* eph, const orbit_time* po, on_sat_state* s) {
  const orbit_time o = *po;
  const double a = o.a, n = o.n, tk = o.tk, se = o.se, ce = o.ce;
  const double one_ece = 1.0 - eph->e * ce, root = sqrt(1.0 - eph->e * eph->e);
  const double ek_dot = n / one_ece;
  const double snu = root * se / one_ece, cnu = (ce - eph->e) / one_ece;
  const double sw = sin(eph->omega), cw = cos(eph->omega);
  const double sphi = snu * cw + cnu * sw, cphi = cnu * cw - snu * sw; /* phi = nu + omega */
  const double s2 = 2.0 * sphi * cphi, c2 = cphi * cphi - sphi * sphi;
  double sdu = 0.0, cdu = 0.0;
  sin_cos_small(eph->cus * s2 + eph->cuc * c2, &sdu, &cdu);
  const double su = sphi * cdu + cphi * sdu, cu = cphi * cdu - sphi * sdu; /* u = phi + du */
  const double r = a * one_ece + eph->crs * s2 + eph->crc * c2;
  const double inc = eph->i0 + eph->cis * s2 + eph->cic * c2 + eph->idot * tk;
  const double nu_dot = ek_dot * root / one_ece;
  const double u_dot = nu_dot * (1.0 + 2.0 * (eph->cus * c2 - eph->cuc * s2));
  const double r_dot = a * eph->e * se * ek_dot + 2.0 * nu_dot * (eph->crs * c2 - eph->crc * s2);
  const double i_dot = eph->idot + 2.0 * nu_dot * (eph->cis * c2 - eph->cic * s2);
  const double xp = r * cu, yp = r * su;
  const double xp_dot = r_dot * cu - r * u_dot * su, yp_dot = r_dot * su + r * u_dot * cu;
  const double om = eph->omega0 + (eph->omega_dot - ON_OMEGA_E) * tk - ON_OMEGA_E * eph->toe;
  const double om_dot = eph->omega_dot - ON_OMEGA_E;
  const double co = cos(om), so = sin(om), ci = cos(inc), si = sin(inc);
  s->pos[0] = xp * co - yp * ci * so;
  s->pos[1] = xp * so + yp * ci * co;
  s->pos[2] = yp * si;
  s->vel[0] = xp_dot * co - yp_dot * ci * so + yp * si * so * i_dot - s->pos[1] * om_dot;
  s->vel[1] = xp_dot * so + yp_dot * ci * co - yp * si * co * i_dot + s->pos[0] * om_dot;
  s->vel[2] = yp_dot * si + yp * ci * i_dot;
  s->clock = sv_clock(eph, &o);
  s->clock_rate = eph->af1 + 2.0 * eph->af2 * o.tc + ON_REL_F * eph->e * eph->sqrt_a * ce * ek_dot;
}

on_status on_sat_state_at(const on_ephemeris* eph, int32_t week, double tow, on_sat_state* s) {
  if (!eph || !s) return ON_ERR_NULL;
  orbit_time o;
  const on_status st = orbit_at(eph, week, tow, &o);
  if (st != ON_OK) return st;
  state_from_orbit(eph, &o, s);
  return ON_OK;
}

/* One orbit evaluation for a received signal: Kepler's equation solved at t0 (the reception
 * time less the signal's travel, pr / c), the SV clock there, then the orbit carried to the
 * transmit time t0 - dt_sv by Newton steps from E(t0) (the step's mean anomaly is n dt_sv,
 * below 1e-6 rad, so one or two steps of angle addition, no sin/cos call). The fixed point
 * t_tx = t0 - dt_sv(t_tx) is taken after one step: dt_sv moves by af1 dt_sv plus the
 * relativistic term's change, ~2e-14 s (6 um of range) for |dt_sv| <= 1 ms. */
on_status on_sat_state_for_signal(const on_ephemeris* eph, int32_t week, double t0,
                                  on_sat_state* s) {
  if (!eph || !s) return ON_ERR_NULL;
  orbit_time o;
  on_status st = orbit_at(eph, week, t0, &o);
  if (st != ON_OK) return st;
  const double t_tx = t0 - sv_clock(eph, &o);
  st = orbit_times(eph, week, t_tx, &o);
  if (st != ON_OK) return st;
  kepler_newton(eph->m0 + o.n * o.tk, eph->e, &o.ek, &o.se, &o.ce);
  state_from_orbit(eph, &o, s);
  return ON_OK;
}

void on_ephemeris_store_clear(on_ephemeris_store* s) {
  for (int32_t prn = 0; prn <= ON_MAX_SV; ++prn) s->valid[prn] = 0u;
}
