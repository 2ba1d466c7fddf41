/* Receiver navigation filter: input validation, propagation, sequential updates, output. */
#include "oscnav/on_filter.h"

#include <math.h>

#include "oscnav/on_geodesy.h"
#include "oscnav/on_profile.h"
#include "oscnav/on_select.h"

_Static_assert(ON_MODEL_DYN_STATES <= ON_MAX_DYN, "dynamic block exceeds the UD workspace");
_Static_assert(ON_MODEL_DYN_SPLIT == ON_UD_FIXED_ND1 && ON_MODEL_DYN_STATES == ON_UD_FIXED_ND,
               "the model's dynamic split must be the one the UD kernels are compiled for");

#define ON_COAST_LIMIT_US 30000000LL /* [us] no update for longer = coasting */

static on_status reject(on_filter* f, on_reject_reason why, on_status st) {
  f->diag.rejected[why]++;
  f->sol.status = (int32_t)st;
  return st;
}

static int finite_n(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!isfinite(v[i])) return 0;
  return 1;
}

/* ---- small 3 x 3 helpers (row-major) ---- */
static void dcm_from_euler(const double rpy[3], double c[9]) {
  const double cr = cos(rpy[0]), sr = sin(rpy[0]), cp = cos(rpy[1]), sp = sin(rpy[1]);
  const double cy = cos(rpy[2]), sy = sin(rpy[2]);
  c[0] = cp * cy;
  c[1] = sr * sp * cy - cr * sy;
  c[2] = cr * sp * cy + sr * sy;
  c[3] = cp * sy;
  c[4] = sr * sp * sy + cr * cy;
  c[5] = cr * sp * sy - sr * cy;
  c[6] = -sp;
  c[7] = sr * cp;
  c[8] = cr * cp;
}

static void euler_from_dcm(const double c[9], double rpy[3]) {
  double s = -c[6];
  if (s > 1.0) s = 1.0;
  if (s < -1.0) s = -1.0;
  rpy[0] = atan2(c[7], c[8]);
  rpy[1] = asin(s);
  rpy[2] = atan2(c[3], c[0]);
}

/* Error-state derivative at an INS sample (same model as on_model, applied sparsely). */
static void error_derivative(const on_filter* f, const on_ins_sample* s, const on_real* x,
                             on_real* xd) {
  const on_config* cfg = &f->cfg;
  on_local_earth le;
  on_local_earth_at(s->lat, s->h, &le);
  const double g = le.g, r = sqrt(le.rm * le.rn);
  double wie[3], rho[3];
  on_navigation_rates(&le, s->v_ned, wie, rho);
  double dv[3], psi[3], w2[3], w1[3];
  for (int i = 0; i < 3; ++i) {
    dv[i] = (double)x[ON_S_VN + i];
    psi[i] = (double)x[ON_S_PSIN + i];
    w2[i] = 2.0 * wie[i] + rho[i];
    w1[i] = wie[i] + rho[i];
  }
  const double loop = (double)x[ON_S_H] - (double)x[ON_S_BARO];
  const double* fs = s->f_ned;
  xd[ON_S_RN] = x[ON_S_VN];
  xd[ON_S_RE] = x[ON_S_VE];
  xd[ON_S_H] = (on_real)(-dv[2] - (double)cfg->baro_k1 * loop);
  /* -psi x f - w2 x dv + dg + mu */
  const double fxp[3] = {fs[1] * psi[2] - fs[2] * psi[1], fs[2] * psi[0] - fs[0] * psi[2],
                         fs[0] * psi[1] - fs[1] * psi[0]};
  const double wxv[3] = {w2[1] * dv[2] - w2[2] * dv[1], w2[2] * dv[0] - w2[0] * dv[2],
                         w2[0] * dv[1] - w2[1] * dv[0]};
  xd[ON_S_VN] = (on_real)(fxp[0] - wxv[0] - g / r * (double)x[ON_S_RN] + (double)x[ON_S_MUN]);
  xd[ON_S_VE] = (on_real)(fxp[1] - wxv[1] - g / r * (double)x[ON_S_RE] + (double)x[ON_S_MUE]);
  xd[ON_S_VD] = (on_real)(fxp[2] - wxv[2] - 2.0 * g / r * (double)x[ON_S_H] + (double)x[ON_S_MUD] +
                          (double)cfg->baro_k2 * loop);
  const double wxp[3] = {w1[1] * psi[2] - w1[2] * psi[1], w1[2] * psi[0] - w1[0] * psi[2],
                         w1[0] * psi[1] - w1[1] * psi[0]};
  for (int i = 0; i < 3; ++i) {
    xd[ON_S_PSIN + i] = (on_real)(-wxp[i] + (double)x[ON_S_EPSN + i]);
    xd[ON_S_EPSN + i] = ON_R(0.0);
    xd[ON_S_MUN + i] = ON_R(0.0);
  }
  xd[ON_S_BARO] = -x[ON_S_BARO] / cfg->baro_tau;
  xd[ON_S_B] = x[ON_S_D] + x[ON_S_X1F];
  xd[ON_S_D] = ON_R(0.0);
  xd[ON_S_X1F] = -cfg->flicker_b1 * (x[ON_S_X1F] - x[ON_S_X2F]);
  xd[ON_S_X2F] = -cfg->flicker_b2 * x[ON_S_X2F];
  if (f->n > ON_S_WARMUP) {
    xd[ON_S_B] += x[ON_S_WARMUP];
    xd[ON_S_WARMUP] = -x[ON_S_WARMUP] / cfg->warmup_tau;
  }
}

static void update_sigma(on_filter* f) {
  for (int32_t i = 0; i < f->n; ++i) {
    const on_real p = on_ud_variance(&f->ud, f->n, i);
    f->sol.sigma[i] = p > ON_R(0.0) ? (on_real)sqrt((double)p) : ON_R(0.0);
  }
  for (int i = 0; i < 3; ++i) {
    f->sol.sigma_pos[i] = (double)f->sol.sigma[ON_S_RN + i];
    f->sol.sigma_vel[i] = (double)f->sol.sigma[ON_S_VN + i];
  }
}

/* Corrected navigation = INS output minus the estimated INS errors (feed-forward). */
static void update_solution(on_filter* f) {
  const on_ins_sample* s = &f->ins;
  const on_real* x = f->x_out;
  on_solution* o = &f->sol;
  on_local_earth le;
  on_local_earth_at(s->lat, s->h, &le);
  const double dlat = (double)x[ON_S_RN] / le.rm;
  const double dlon = (double)x[ON_S_RE] / (le.rn * le.cos_lat);
  o->utime = s->utime;
  o->lat = s->lat - dlat;
  o->lon = s->lon - dlon;
  o->h = s->h - (double)x[ON_S_H];
  for (int i = 0; i < 3; ++i) o->v_ned[i] = s->v_ned[i] - (double)x[ON_S_VN + i];
  /* Platform-to-true-NED angle phi = psi + dtheta; C_bn = (I + [phi x]) C_bp. */
  const double phi[3] = {(double)x[ON_S_PSIN] + dlon * le.cos_lat, (double)x[ON_S_PSIE] - dlat,
                         (double)x[ON_S_PSID] - dlon * le.sin_lat};
  double cbp[9], cbn[9];
  dcm_from_euler(s->attitude, cbp);
  const double sk[9] = {1.0, -phi[2], phi[1], phi[2], 1.0, -phi[0], -phi[1], phi[0], 1.0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      cbn[3 * i + j] = sk[3 * i] * cbp[j] + sk[3 * i + 1] * cbp[3 + j] + sk[3 * i + 2] * cbp[6 + j];
  euler_from_dcm(cbn, o->attitude);
  o->clock_bias = (double)x[ON_S_B];
  o->clock_drift =
      (double)x[ON_S_D] + (double)x[ON_S_X1F] + (f->n > ON_S_WARMUP ? (double)x[ON_S_WARMUP] : 0.0);
  o->num_states = f->n;
  for (int32_t i = 0; i < f->n; ++i) o->state[i] = x[i];
  if (!f->have_epoch)
    o->health = 2;
  else
    o->health = (s->utime - f->diag.utime > ON_COAST_LIMIT_US) ? 1 : 0;
}

on_status on_init(on_filter* f, const on_config* cfg, on_ephemeris_store* eph) {
  if (!f || !cfg || !eph) return ON_ERR_NULL;
  const on_status st = on_config_validate(cfg);
  if (st != ON_OK) return st;
  unsigned char* bytes = (unsigned char*)f; /* zero every field (no library call needed) */
  for (unsigned long i = 0; i < (unsigned long)sizeof *f; ++i) bytes[i] = 0u;
  f->cfg = *cfg;
  f->eph = eph;
  f->n = on_config_num_states(cfg);
  on_ud_init_diag(&f->ud, f->n, cfg->p0_sigma);
  f->clock.dt = -1.0;
  f->initialized = 1;
  f->sol.health = 2;
  update_sigma(f);
  return ON_OK;
}

on_status on_load_ephemeris(on_filter* f, const on_ephemeris* e) {
  if (!f || !e) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  const on_status st = on_ephemeris_check(e);
  if (st != ON_OK) return reject(f, ON_REJ_BAD_EPHEMERIS, st);
  f->eph->eph[e->prn] = *e;
  f->eph->valid[e->prn] = 1;
  return ON_OK;
}

static on_status validate_ins(const on_filter* f, const on_ins_sample* s, on_reject_reason* why) {
  const double v[] = {s->lat,      s->lon,         s->h,           s->v_ned[0],    s->v_ned[1],
                      s->v_ned[2], s->attitude[0], s->attitude[1], s->attitude[2], s->f_ned[0],
                      s->f_ned[1], s->f_ned[2],    s->baro_alt};
  if (!finite_n(v, (int)(sizeof v / sizeof v[0]))) {
    *why = ON_REJ_NONFINITE;
    return ON_ERR_NONFINITE;
  }
  const double pi = 3.14159265358979323846;
  int ok = fabs(s->lat) <= 0.5 * pi && fabs(s->lon) <= 2.0 * pi && s->h > -1000.0 && s->h < 1e5;
  for (int i = 0; i < 3; ++i)
    ok = ok && fabs(s->v_ned[i]) < 1000.0 && fabs(s->f_ned[i]) < 500.0 &&
         fabs(s->attitude[i]) <= 2.0 * pi;
  if (!ok) {
    *why = ON_REJ_RANGE;
    return ON_ERR_RANGE;
  }
  if (f->have_ins) {
    if (s->utime <= f->ins.utime) {
      *why = ON_REJ_TIME_BACKWARDS;
      return ON_ERR_TIME_BACKWARDS;
    }
    if ((double)(s->utime - f->ins.utime) * 1e-6 > (double)f->cfg.max_ins_gap) {
      *why = ON_REJ_TIME_GAP;
      return ON_ERR_TIME_GAP;
    }
  }
  return ON_OK;
}

on_status on_ins_sample_in(on_filter* f, const on_ins_sample* s) {
  if (!f || !s) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  on_reject_reason why = ON_REJ_RANGE;
  const on_status st = validate_ins(f, s, &why);
  if (st != ON_OK) return reject(f, why, st);
  if (f->have_ins) {
    /* Output state: Euler step of the error dynamics over the sample interval. */
    const on_real dt = (on_real)((double)(s->utime - f->ins.utime) * 1e-6);
    on_real xd[ON_MAX_STATES];
    error_derivative(f, s, f->x_out, xd);
    for (int32_t i = 0; i < f->n; ++i) f->x_out[i] += xd[i] * dt;
  } else {
    f->epoch_utime = s->utime; /* P0 holds at the first INS sample */
  }
  for (int i = 0; i < 3; ++i) f->f_sum[i] += s->f_ned[i];
  f->f_count++;
  f->ins = *s;
  f->have_ins = 1;
  f->diag.ins_samples++;
  update_solution(f);
  f->sol.status = ON_OK;
  return ON_OK;
}

static on_status validate_epoch(const on_filter* f, const on_gnss_epoch* e, on_reject_reason* why) {
  *why = ON_REJ_RANGE;
  if (!isfinite(e->rx_tow)) {
    *why = ON_REJ_NONFINITE;
    return ON_ERR_NONFINITE;
  }
  if (e->num_channels < 0 || e->num_channels > ON_MAX_CHANNELS || e->rx_week < 0 ||
      e->rx_week > 9999 || e->rx_tow < 0.0 || e->rx_tow >= ON_SECONDS_PER_WEEK)
    return ON_ERR_RANGE;
  for (int32_t i = 0; i < e->num_channels; ++i) {
    const on_channel* c = &e->ch[i];
    const double v[3] = {c->pr, c->prr, c->cn0};
    if (!finite_n(v, 3)) {
      *why = ON_REJ_NONFINITE;
      return ON_ERR_NONFINITE;
    }
    if (c->prn < 1 || c->prn > ON_MAX_SV || c->pr < 1e7 || c->pr > 4e7 || fabs(c->prr) > 2e4 ||
        c->cn0 < 0.0 || c->cn0 > 70.0)
      return ON_ERR_RANGE;
    for (int32_t j = 0; j < i; ++j)
      if (e->ch[j].prn == c->prn) {
        *why = ON_REJ_DUPLICATE_PRN;
        return ON_ERR_DUPLICATE_PRN;
      }
  }
  if (f->have_epoch && e->utime <= f->diag.utime) {
    *why = ON_REJ_TIME_BACKWARDS;
    return ON_ERR_TIME_BACKWARDS;
  }
  if (fabs((double)(e->utime - f->ins.utime)) * 1e-6 > (double)f->cfg.max_epoch_lag) {
    *why = ON_REJ_TIME_GAP;
    return ON_ERR_TIME_GAP;
  }
  return ON_OK;
}

/* Predicted range/rate from the INS position, light time and Sagnac (IS-GPS-200 20.3.3.4.3). */
static on_status channel_geometry(const on_filter* f, const on_gnss_epoch* e, const on_channel* c,
                                  on_geometry* out) {
  const on_ephemeris* eph = &f->eph->eph[c->prn];
  const on_ins_sample* s = &f->ins;
  double ru[3], cen[9];
  on_geodetic_to_ecef(s->lat, s->lon, s->h, ru);
  on_ecef_to_ned(s->lat, s->lon, cen);
  double vu[3];
  for (int i = 0; i < 3; ++i)
    vu[i] = cen[i] * s->v_ned[0] + cen[3 + i] * s->v_ned[1] + cen[6 + i] * s->v_ned[2];
  on_sat_state sat;
  double t_tx = e->rx_tow - c->pr / ON_C;
  for (int it = 0; it < 2; ++it) { /* transmit time corrected by the SV clock */
    const on_status st = on_sat_state_at(eph, e->rx_week, t_tx, &sat);
    if (st != ON_OK) return st;
    t_tx = e->rx_tow - c->pr / ON_C - sat.clock;
  }
  const on_status st = on_sat_state_at(eph, e->rx_week, t_tx, &sat);
  if (st != ON_OK) return st;
  double rho = 0.0, rs[3] = {0}, vs[3] = {0};
  double tau = 0.075;
  for (int it = 0; it < 3; ++it) { /* Earth rotation during the transit time */
    const double a = ON_OMEGA_E * tau, ca = cos(a), sa = sin(a);
    rs[0] = ca * sat.pos[0] + sa * sat.pos[1];
    rs[1] = -sa * sat.pos[0] + ca * sat.pos[1];
    rs[2] = sat.pos[2];
    vs[0] = ca * sat.vel[0] + sa * sat.vel[1];
    vs[1] = -sa * sat.vel[0] + ca * sat.vel[1];
    vs[2] = sat.vel[2];
    const double d[3] = {rs[0] - ru[0], rs[1] - ru[1], rs[2] - ru[2]};
    rho = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    tau = rho / ON_C;
  }
  double u[3], rate = 0.0;
  for (int i = 0; i < 3; ++i) {
    u[i] = (rs[i] - ru[i]) / rho;
    rate += u[i] * (vs[i] - vu[i]);
  }
  for (int i = 0; i < 3; ++i)
    out->u_ned[i] = cen[3 * i] * u[0] + cen[3 * i + 1] * u[1] + cen[3 * i + 2] * u[2];
  out->prn = c->prn;
  out->flags = c->flags;
  out->z_pr = c->pr - (rho - ON_C * sat.clock);
  out->z_prr = c->prr - (rate - ON_C * sat.clock_rate);
  return ON_OK;
}

on_status on_propagate(on_filter* f) {
  if (!f) return ON_ERR_NULL;
  if (!f->initialized || !f->have_ins) return ON_ERR_NOT_INIT;
  const double dt = (double)(f->ins.utime - f->epoch_utime) * 1e-6;
  if (!(dt > 0.0)) return ON_OK;
  on_model_context ctx;
  ctx.lat = f->ins.lat;
  ctx.h = f->ins.h;
  for (int i = 0; i < 3; ++i) {
    ctx.v_ned[i] = f->ins.v_ned[i];
    ctx.f_ned[i] = f->f_count > 0 ? f->f_sum[i] / (double)f->f_count : f->ins.f_ned[i];
  }
  on_status st = on_model_discretize(&f->cfg, f->n, &ctx, dt, &f->clock, &f->work.model, &f->model);
  if (st != ON_OK) return st;
  st = on_ud_time_update(&f->ud, f->n, ON_MODEL_DYN_SPLIT, ON_MODEL_DYN_STATES, f->model.phi,
                         f->model.noise, f->model.nq, &f->work.ud);
  if (st != ON_OK) return st;
  ON_PROFILE_MARK(ON_PROF_STATE_PROP);
  on_real xn[ON_MAX_STATES];
  for (int32_t i = 0; i < f->n; ++i) xn[i] = on_sparse_dot(&f->model.phi[i], f->x);
  for (int32_t i = 0; i < f->n; ++i) f->x[i] = xn[i];
  f->epoch_utime = f->ins.utime;
  for (int i = 0; i < 3; ++i) f->f_sum[i] = 0.0;
  f->f_count = 0;
  return ON_OK;
}

void on_begin_epoch(on_filter* f) {
  f->diag.num_meas = 0;
  f->diag.nis = ON_R(0.0);
}

on_status on_update_scalar(on_filter* f, int32_t prn, int32_t type, const double u_ned[3],
                           double z) {
  if (!f || !u_ned) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  if (f->diag.num_meas >= ON_MAX_MEAS) return ON_ERR_BUFFER;
  if (!isfinite(z) || !finite_n(u_ned, 3)) return reject(f, ON_REJ_NONFINITE, ON_ERR_NONFINITE);
  if (type == 0) {
    on_model_h_pr(&f->cfg, f->n, u_ned, &f->scratch_h);
  } else {
    on_model_h_prr(&f->cfg, f->n, u_ned, &f->scratch_h);
  }
  const on_real r = type == 0 ? f->cfg.r_pr : f->cfg.r_prr;
  const on_sparse_row* h = &f->scratch_h;
  const on_real nu = (on_real)z - on_sparse_dot(h, f->x);
  const on_real s = on_ud_innovation_variance(&f->ud, f->n, h, r * r, f->scratch_f, f->scratch_v);
  on_diagnostics* d = &f->diag;
  const int32_t k = d->num_meas++;
  d->meas_prn[k] = prn;
  d->meas_type[k] = type;
  d->meas_z[k] = (on_real)z;
  for (int i = 0; i < 3; ++i) d->meas_los[k][i] = (on_real)u_ned[i];
  d->innovation[k] = nu;
  d->innovation_sigma[k] = (on_real)sqrt((double)s);
  d->accepted[k] = 0;
  if (!isfinite((double)nu) || !(s > ON_R(0.0))) {
    d->rejected[ON_REJ_NUMERIC]++;
    return ON_ERR_NUMERIC;
  }
  if (nu * nu > f->cfg.gate_chi2 * s) {
    d->rejected[type == 0 ? ON_REJ_GATE_PR : ON_REJ_GATE_PRR]++;
    return ON_OK; /* rejected by the gate: counted, the estimate is untouched */
  }
  if (on_ud_scalar_update(&f->ud, f->n, f->x, nu, r * r, f->scratch_f, f->scratch_v,
                          f->scratch_k) != ON_OK) {
    d->rejected[ON_REJ_NUMERIC]++;
    return ON_ERR_NUMERIC;
  }
  d->accepted[k] = 1;
  d->nis += nu * nu / s;
  return ON_OK;
}

on_status on_gnss_epoch_in(on_filter* f, const on_gnss_epoch* e) {
  if (!f || !e) return ON_ERR_NULL;
  if (!f->initialized || !f->have_ins) return ON_ERR_NOT_INIT;
  ON_PROFILE_MARK(ON_PROF_EPOCH_CHECK);
  on_reject_reason why = ON_REJ_RANGE;
  on_status st = validate_epoch(f, e, &why);
  if (st != ON_OK) return reject(f, why, st);

  /* Usable channels: ephemeris present, well-formed and healthy (others are counted and
   * skipped). The store is caller-owned and may be written by other modules, so each entry is
   * checked again here, not only in on_load_ephemeris. */
  ON_PROFILE_MARK(ON_PROF_GEOMETRY);
  on_geometry* geo = f->geo; /* per-epoch scratch lives in the filter (keeps the stack small) */
  double(*u)[3] = f->los;
  int32_t m = 0;
  for (int32_t i = 0; i < e->num_channels; ++i) {
    const on_channel* c = &e->ch[i];
    if (!f->eph->valid[c->prn]) {
      f->diag.rejected[ON_REJ_NO_EPHEMERIS]++;
      continue;
    }
    const on_ephemeris* eph = &f->eph->eph[c->prn];
    if (eph->prn != c->prn || on_ephemeris_check(eph) != ON_OK) {
      f->diag.rejected[ON_REJ_BAD_EPHEMERIS]++;
      continue;
    }
    if (eph->health != 0) {
      f->diag.rejected[ON_REJ_UNHEALTHY]++;
      continue;
    }
    if (channel_geometry(f, e, c, &geo[m]) != ON_OK) {
      f->diag.rejected[ON_REJ_NO_EPHEMERIS]++;
      continue;
    }
    for (int j = 0; j < 3; ++j) u[m][j] = geo[m].u_ned[j];
    ++m;
  }
  int32_t sel[ON_MAX_CHANNELS];
  int32_t num_sel = 0;
  double gdop = 0.0;
  ON_PROFILE_MARK(ON_PROF_SELECTION);
  st = on_select_best_gdop((const double(*)[3])u, m, f->cfg.num_select, sel, &num_sel, &gdop);
  if (st != ON_OK) {
    f->sol.status = (int32_t)st;
    return st;
  }
  st = on_propagate(f);
  if (st != ON_OK) return reject(f, ON_REJ_NUMERIC, st);

  ON_PROFILE_MARK(ON_PROF_UPDATES);
  on_diagnostics* d = &f->diag;
  on_begin_epoch(f);
  d->num_used_prn = num_sel;
  d->gdop = (on_real)gdop;
  for (int32_t k = 0; k < num_sel; ++k) {
    const on_geometry* g = &geo[sel[k]];
    d->used_prn[k] = g->prn;
    if (g->flags & 1) (void)on_update_scalar(f, g->prn, 0, g->u_ned, g->z_pr);
    if (g->flags & 2) (void)on_update_scalar(f, g->prn, 1, g->u_ned, g->z_prr);
  }
  for (int32_t i = 0; i < f->n; ++i) f->x_out[i] = f->x[i];
  f->have_epoch = 1;
  d->epochs++;
  d->utime = e->utime;
  d->status = ON_OK;
  ON_PROFILE_MARK(ON_PROF_OUTPUT);
  update_sigma(f);
  update_solution(f);
  f->sol.status = ON_OK;
  ON_PROFILE_MARK(ON_PROF_OTHER);
  return ON_OK;
}

on_status on_get_solution(const on_filter* f, on_solution* out) {
  if (!f || !out) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  *out = f->sol;
  return ON_OK;
}

on_status on_get_diagnostics(const on_filter* f, on_diagnostics* out) {
  if (!f || !out) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  *out = f->diag;
  return ON_OK;
}

on_status on_get_covariance(const on_filter* f, on_real p[][ON_MAX_STATES]) {
  if (!f || !p) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  for (int32_t i = 0; i < f->n; ++i)
    for (int32_t j = 0; j < f->n; ++j) {
      on_real s = ON_R(0.0);
      const int32_t k0 = i > j ? i : j;
      for (int32_t k = k0; k < f->n; ++k) s += f->ud.u[i][k] * f->ud.d[k] * f->ud.u[j][k];
      p[i][j] = s;
    }
  return ON_OK;
}
