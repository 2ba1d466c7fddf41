/* Minimal integration of the oscnav filter (firmware/README.md), compiled and run by the test
 * suite: a receiver standing still, an INS at 50 Hz, GNSS epochs every 10 s for 5 minutes.
 *
 * Everything the filter needs is caller-owned and static here (no heap). The example makes its
 * own measurements from the ephemerides with the filter's geometry convention (light time,
 * Earth rotation, satellite clock): a real receiver's measurement layer delivers them instead,
 * with the ionosphere and troposphere already corrected (the filter does not model them).
 * Exits 0 when the solution is healthy, within 3 m of the true position (the INS alone is 24 m
 * off) and inside 3 sigma on every axis. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "oscnav/on_filter.h"
#include "oscnav/on_geodesy.h"

#define NUM_SV 24
#define INS_RATE_HZ 50
#define EPOCH_S 10
#define DURATION_S 300
#define TOW0 345600.0 /* [s] GPS time of week at start */
#define WEEK 2086
#define DEG (3.14159265358979323846 / 180.0)

/* Caller-owned state: the filter (~16 KB) and the ephemeris store (~6 KB). */
static on_filter filter;
static on_ephemeris_store store;

/* An angle into [-pi, pi): the LNAV angle fields span +-1 semicircle. */
static double wrap(double a) {
  while (a >= 180.0 * DEG) a -= 360.0 * DEG;
  return a;
}

/* A 24-satellite constellation: 6 planes x 4, circular-ish GPS orbits, toe at the start. */
static void make_ephemeris(int k, on_ephemeris* e) {
  memset(e, 0, sizeof *e);
  e->prn = k + 1;
  e->week = WEEK;
  e->iode = 7;
  e->toe = e->toc = TOW0;
  e->sqrt_a = 5153.6;
  e->e = 0.005;
  e->i0 = 55.0 * DEG;
  e->omega0 = wrap((k / 4) * 60.0 * DEG);
  e->m0 = wrap((k % 4) * 90.0 * DEG + (k / 4) * 15.0 * DEG);
  e->omega_dot = -8.0e-9;
  e->af0 = 1.0e-5 * ((k % 5) - 2); /* [s] satellite clock offsets, corrected by the filter */
}

/* Pseudo-range and rate of satellite e seen at (week, tow) from ECEF position ru (at rest),
 * for a receiver clock bias b [m]; returns the elevation [rad]. */
static double measure(const on_ephemeris* e, const double ru[3], const double cen[9], double tow,
                      double b, double* pr, double* prr) {
  double tau = 0.075, rho = 0.0, rs[3] = {0}, vs[3] = {0};
  on_sat_state s;
  for (int it = 0; it < 4; ++it) { /* transmit time; Earth rotation during the transit */
    on_sat_state_at(e, WEEK, tow - tau, &s);
    const double a = ON_OMEGA_E * tau, ca = cos(a), sa = sin(a);
    rs[0] = ca * s.pos[0] + sa * s.pos[1];
    rs[1] = -sa * s.pos[0] + ca * s.pos[1];
    rs[2] = s.pos[2];
    vs[0] = ca * s.vel[0] + sa * s.vel[1];
    vs[1] = -sa * s.vel[0] + ca * s.vel[1];
    vs[2] = s.vel[2];
    const double d[3] = {rs[0] - ru[0], rs[1] - ru[1], rs[2] - ru[2]};
    rho = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    tau = rho / ON_C + s.clock;
  }
  double rate = 0.0, u[3];
  for (int i = 0; i < 3; ++i) {
    u[i] = (rs[i] - ru[i]) / rho;
    rate += u[i] * vs[i];
  }
  *pr = rho + b - ON_C * s.clock;
  *prr = rate - ON_C * s.clock_rate;
  const double down = cen[6] * u[0] + cen[7] * u[1] + cen[8] * u[2];
  return asin(-down);
}

int main(void) {
  /* 1. Configuration: the paper's filter, the clock model from the oscillator's h-parameters
   *    (no host code involved), then checked. */
  on_config cfg;
  if (on_config_default(&cfg, ON_FILTER_PAPER) != ON_OK ||
      on_config_clock(&cfg, 8.0e-20, 2.0e-21, 4.0e-23, 10.0, 0.0) != ON_OK ||
      on_config_validate(&cfg) != ON_OK) {
    fprintf(stderr, "configuration refused\n");
    return 1;
  }
  /* 2. Init with the caller-owned store, then every broadcast ephemeris as it arrives. */
  if (on_init(&filter, &cfg, &store) != ON_OK) return 1;
  on_ephemeris eph[NUM_SV];
  for (int k = 0; k < NUM_SV; ++k) {
    make_ephemeris(k, &eph[k]);
    const on_status st = on_load_ephemeris(&filter, &eph[k]);
    if (st != ON_OK) {
      fprintf(stderr, "ephemeris PRN %d refused (status %d)\n", k + 1, (int)st);
      return 1;
    }
  }
  const double lat = 45.0 * DEG, lon = 7.0 * DEG, h = 300.0, clock_bias_m = 120.0;
  double ru[3], cen[9];
  on_geodetic_to_ecef(lat, lon, h, ru);
  on_ecef_to_ned(lat, lon, cen);
  on_local_earth le;
  on_local_earth_at(lat, h, &le);
  /* 3. The loop: every INS sample, then the GNSS epoch of the same time (time tags on the INS
   *    time base, microseconds). */
  on_solution sol;
  int epochs = 0;
  for (int k = 0; k <= DURATION_S * INS_RATE_HZ; ++k) {
    const int64_t utime = (int64_t)k * (1000000 / INS_RATE_HZ);
    on_ins_sample s;
    memset(&s, 0, sizeof s);
    s.utime = utime;
    s.lat = lat + 3.0e-6; /* the INS is off by ~19 m north and 15 m up: the filter fixes it */
    s.lon = lon;
    s.h = h + 15.0;
    s.f_ned[2] = -le.g; /* level and at rest: specific force is -g down */
    s.baro_alt = h;
    if (on_ins_sample_in(&filter, &s) != ON_OK) return 1;
    if (k % (EPOCH_S * INS_RATE_HZ) != 0) continue;
    on_gnss_epoch e;
    memset(&e, 0, sizeof e);
    e.utime = utime;
    e.rx_week = WEEK;
    e.rx_tow = TOW0 + (double)utime * 1e-6 + clock_bias_m / ON_C;
    for (int p = 0; p < NUM_SV && e.num_channels < ON_MAX_CHANNELS; ++p) {
      double pr, prr;
      if (measure(&eph[p], ru, cen, TOW0 + (double)utime * 1e-6, clock_bias_m, &pr, &prr) <
          10.0 * DEG)
        continue;
      on_channel* c = &e.ch[e.num_channels++];
      c->prn = p + 1;
      c->pr = pr;
      c->prr = prr;
      c->cn0 = 45.0;
      c->flags = ON_CH_PR_VALID | ON_CH_PRR_VALID;
    }
    const on_status st = on_gnss_epoch_in(&filter, &e);
    if (st != ON_OK) {
      fprintf(stderr, "epoch at %.0f s refused (status %d)\n", (double)utime * 1e-6, (int)st);
      return 1;
    }
    ++epochs;
  }
  /* 4. The corrected solution (feed-forward: the INS itself is never reset). */
  on_get_solution(&filter, &sol);
  const double dn = (sol.lat - lat) * le.rm, de = (sol.lon - lon) * le.rn * le.cos_lat;
  const double du = sol.h - h, err = sqrt(dn * dn + de * de + du * du);
  printf(
      "minimal_integration: %d epochs, health %d, flags %d, position error %.2f m "
      "(N %.2f, E %.2f, U %.2f; 1-sigma %.2f, %.2f, %.2f), clock bias %.1f m (true %.1f), "
      "HPL %.1f m\n",
      epochs, (int)sol.health, (int)sol.flags, err, dn, de, du, sol.sigma_pos[0], sol.sigma_pos[1],
      sol.sigma_pos[2], sol.clock_bias, clock_bias_m, sol.hpl);
  const int inside = fabs(dn) < 3.0 * sol.sigma_pos[0] && fabs(de) < 3.0 * sol.sigma_pos[1] &&
                     fabs(du) < 3.0 * sol.sigma_pos[2];
  return sol.health == ON_HEALTH_GOOD && err < 3.0 && inside ? 0 : 1;
}
