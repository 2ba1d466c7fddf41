/* Receiver navigation filter: input validation, propagation, sequential updates, output. */
#include "oscnav/on_filter.h"

#include <math.h>

#include "oscnav/on_geodesy.h"
#include "oscnav/on_profile.h"
#include "oscnav/on_select.h"

_Static_assert(ON_MODEL_DYN_STATES <= ON_MAX_DYN, "dynamic block exceeds the UD workspace");
_Static_assert(ON_MODEL_DYN_SPLIT == ON_UD_FIXED_ND1 && ON_MODEL_DYN_STATES == ON_UD_FIXED_ND,
               "the model's dynamic split must be the one the UD kernels are compiled for");

#define ON_COAST_LIMIT_US 30000000LL /* [us] no accepted update for longer = coasting */
#define ON_RECOVER_EPOCHS 3          /* [-] good epochs after an event before health is good */
#define ON_DIVERGE_EPOCHS 3          /* [-] epochs in a row with most PRs gated = divergence */
#define ON_REANCHOR_MAX_LEVEL 4      /* [-] re-anchor sigma inflation up to 4^4 = 256 */
#define ON_PROP_STEP_MAX_S ON_CLOCK_STEP_MAX_S /* [s] longest step of one discretisation (12 s) */
#define ON_PROP_SUBSTEPS_MAX 300 /* [-] = 3600 s (max_coast_s bound) / ON_PROP_STEP_MAX_S */
#define ON_OUT_STEP_MAX_S 1.0    /* [s] output-state Euler sub-step across a bridged gap */
/* [rad] |latitude| limit, 89.5 deg: the north-slaved NED mechanisation and its error model
 * have tan(lat) and 1/cos(lat) terms (transport rate, longitude error), finite but useless
 * at the pole; 89.5 deg keeps them below 115. */
#define ON_LAT_LIMIT 1.562069680534925
#define ON_PI 3.14159265358979323846

/* Why an internal step failed: a malformed row (ON_ERR_CONFIG) is a configuration error, the
 * rest (non-finite, not positive definite) numerical. */
static on_reject_reason failure_reason(on_status st) {
  return st == ON_ERR_CONFIG ? ON_REJ_CONFIG : ON_REJ_NUMERIC;
}

static on_status reject(on_filter* f, on_reject_reason why, on_status st) {
  f->diag.rejected[why]++;
  f->sol.status = (int32_t)st;
  return st;
}

/* b - a [us], saturated to the int64 range: time tags are untrusted input and the plain
 * difference of two int64 can overflow (undefined behaviour, C11 6.5p5). */
static int64_t time_diff_us(int64_t b, int64_t a) {
  if (a < 0 && b > INT64_MAX + a) return INT64_MAX;
  if (a > 0 && b < INT64_MIN + a) return INT64_MIN;
  return b - a;
}

/* Longitude into [-pi, pi) (the input is bounded, so one or two turns at most). */
static double wrap_lon(double lon) {
  for (int i = 0; i < 4 && lon >= ON_PI; ++i) lon -= 2.0 * ON_PI;
  for (int i = 0; i < 4 && lon < -ON_PI; ++i) lon += 2.0 * ON_PI;
  return lon;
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

/* Clock phase and total drift sigma from the clock block's output covariance (which follows
 * x_out between epochs: on_clock_output.h). */
static void clock_sigma(on_filter* f) {
  const on_clock_output* c = &f->clock_out;
  for (int32_t i = ON_S_B; i < f->nb && i < ON_S_B + ON_CLOCK_STATES; ++i) {
    const on_real p = c->p[i - ON_S_B][i - ON_S_B];
    f->sol.sigma[i] = p > ON_R(0.0) ? (on_real)sqrt((double)p) : ON_R(0.0);
  }
  f->sol.sigma_clock_drift = sqrt((double)on_clock_output_drift_variance(c, &f->cfg));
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
  on_clock_output_from_ud(&f->clock_out, &f->ud, f->n, f->nb);
  clock_sigma(f);
  /* At an epoch the count that ends now is the one just measured: with a Doppler state its
   * white FM is estimated, and the drift output (update_solution) includes it, with the
   * variance h P h' over (d, x1f (, w), Doppler) instead of the prior q_b / T. */
  const int32_t dop = on_config_doppler_state(&f->cfg);
  if (dop < 0) return;
  int32_t idx[4], m = 0;
  idx[m++] = ON_S_D;
  idx[m++] = ON_S_X1F;
  if (f->cfg.kind == ON_FILTER_MODIFIED) idx[m++] = ON_S_WARMUP;
  idx[m++] = dop;
  double v = 0.0;
  for (int32_t a = 0; a < m; ++a)
    for (int32_t b = 0; b < m; ++b) v += (double)on_ud_covariance(&f->ud, f->n, idx[a], idx[b]);
  f->sol.sigma_clock_drift = v > 0.0 ? sqrt(v) : 0.0;
}

/* Between epochs the count that ends at the output time is a new one (one Doppler count or
 * more after the epoch; within the first count the overlap is ignored, which can only
 * overstate the sigma): its white FM is unknown, estimate 0 at the Doppler state's prior. */
static void new_doppler_count(on_filter* f) {
  const int32_t dop = on_config_doppler_state(&f->cfg);
  if (dop < 0) return;
  f->x_out[dop] = ON_R(0.0);
  f->sol.sigma[dop] = on_config_initial_sigma(&f->cfg, dop);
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
  o->lon = wrap_lon(s->lon - dlon);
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
  /* The frequency over the Doppler count ending now (with a Doppler state; its estimate is
   * 0 between epochs: new_doppler_count), else the smooth frequency d + x1f (+ w). */
  const int32_t dop = on_config_doppler_state(&f->cfg);
  o->clock_drift = (double)x[ON_S_D] + (double)x[ON_S_X1F] +
                   (f->cfg.kind == ON_FILTER_MODIFIED ? (double)x[ON_S_WARMUP] : 0.0) +
                   (dop >= 0 ? (double)x[dop] : 0.0);
  o->num_states = f->n;
  for (int32_t i = 0; i < f->n; ++i) o->state[i] = x[i];
  int32_t flags = f->diag.num_excluded > 0 ? ON_FLAG_EXCLUDED : 0;
  if (!f->have_epoch) flags |= ON_FLAG_PL_UNAVAILABLE;
  if (f->have_epoch && time_diff_us(s->utime, f->last_update_utime) > ON_COAST_LIMIT_US)
    flags |= ON_FLAG_COASTING;
  if (f->pending_reanchor || f->recover_epochs > 0) flags |= ON_FLAG_RECOVERING;
  if (f->fault_flag) flags |= ON_FLAG_FAULT;
  o->flags = flags;
  if (!f->have_epoch)
    o->health = ON_HEALTH_INVALID;
  else if (flags & (ON_FLAG_COASTING | ON_FLAG_RECOVERING | ON_FLAG_FAULT))
    o->health = ON_HEALTH_DEGRADED;
  else
    o->health = ON_HEALTH_GOOD;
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
  f->nb = on_config_num_base_states(cfg);
  f->rb0 = on_config_first_slot(cfg);
  on_real sigma[ON_MAX_STATES];
  for (int32_t i = 0; i < f->n; ++i)
    sigma[i] = on_config_initial_sigma(cfg, i); /* range-bias slots start free, at the prior */
  on_ud_init_diag(&f->ud, f->n, sigma);
  f->clock.dt = -1.0;
  on_fde_init(&f->fde);
  on_cusum_init(&f->freq_cusum);
  f->initialized = 1;
  f->sol.health = ON_HEALTH_INVALID;
  f->sol.flags = ON_FLAG_PL_UNAVAILABLE;
  update_sigma(f);
  return ON_OK;
}

on_status on_load_ephemeris(on_filter* f, const on_ephemeris* e) {
  if (!f || !e) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  const on_status st = on_ephemeris_check(e);
  if (st != ON_OK) return reject(f, ON_REJ_BAD_EPHEMERIS, st);
  /* The navigation message repeats every 30 s; a data set is identified by its IODE
   * (IS-GPS-200 20.3.4.4) and toe. A repeat of the held set is ignored and counted; a set
   * with another IODE or toe is a new one and replaces it. */
  const on_ephemeris* held = &f->eph->eph[e->prn];
  if (f->eph->valid[e->prn] && held->iode == e->iode && held->toe == e->toe) {
    f->diag.events[ON_EVT_EPHEMERIS_REPEAT]++;
    return ON_OK;
  }
  f->eph->eph[e->prn] = *e;
  f->eph->valid[e->prn] = 1;
  f->diag.events[ON_EVT_EPHEMERIS_NEW]++;
  return ON_OK;
}

/* How an INS sample relates in time to the last accepted one. */
typedef enum {
  ON_INS_NEXT = 0, /* within max_ins_gap: the normal case */
  ON_INS_GAP,      /* forward gap up to max_coast_s: bridged by propagation */
  ON_INS_JUMP      /* forward beyond max_coast_s or back beyond max_ins_backstep: re-anchor */
} on_ins_timing;

/* Content checks of one sample: finite, physical ranges (latitude strictly inside the pole
 * limit, longitude within two turns: it is wrapped on acceptance). */
static on_status check_ins_values(const on_ins_sample* s, on_reject_reason* why) {
  const double v[] = {s->lat,      s->lon,         s->h,           s->v_ned[0],    s->v_ned[1],
                      s->v_ned[2], s->attitude[0], s->attitude[1], s->attitude[2], s->f_ned[0],
                      s->f_ned[1], s->f_ned[2],    s->baro_alt};
  if (!finite_n(v, (int)(sizeof v / sizeof v[0]))) {
    *why = ON_REJ_NONFINITE;
    return ON_ERR_NONFINITE;
  }
  int ok = fabs(s->lat) < ON_LAT_LIMIT && fabs(s->lon) <= ON_LIM_LON_TURNS * 2.0 * ON_PI &&
           s->h > ON_LIM_H_MIN_M && s->h < ON_LIM_H_MAX_M && fabs(s->baro_alt) < ON_LIM_H_MAX_M;
  for (int i = 0; i < 3; ++i)
    ok = ok && fabs(s->v_ned[i]) < ON_LIM_SPEED_MPS && fabs(s->f_ned[i]) < ON_LIM_FORCE_MPS2 &&
         fabs(s->attitude[i]) <= ON_LIM_ANGLE_RAD;
  if (!ok) {
    *why = ON_REJ_RANGE;
    return ON_ERR_RANGE;
  }
  return ON_OK;
}

/* Horizontal and vertical distance [m] between two INS positions (flat-Earth, enough to tell
 * a discontinuity from motion). */
static double ins_distance(const on_ins_fix* a, const on_ins_sample* b) {
  on_local_earth le;
  on_local_earth_at(a->lat, a->h, &le);
  const double dn = (b->lat - a->lat) * le.rm;
  const double de = wrap_lon(b->lon - a->lon) * le.rn * le.cos_lat;
  const double dh = b->h - a->h;
  return sqrt(dn * dn + de * de + dh * dh);
}

/* 1 if b is reachable from a in dt [s] at the configured INS speed limit (+ the slack). */
static int ins_continuous(const on_filter* f, const on_ins_fix* a, const on_ins_sample* b,
                          double dt) {
  return ins_distance(a, b) <= (double)f->cfg.max_ins_speed * dt + ON_INS_TRACK_SLACK_M;
}

#define ON_JUMP_CONFIRM 3 /* [-] consecutive consistent samples that confirm a discontinuity */

/* Time checks and the discontinuity filter. A sample that breaks the track (a time jump
 * beyond max_coast_s forward or max_ins_backstep back, or a position off the track) is
 * refused unless ON_JUMP_CONFIRM consecutive samples agree with each other (a real INS reset
 * or time-base jump): one bogus message can neither move the filter nor lock it out. The
 * candidate bookkeeping is the only state a refused sample changes. */
static on_status validate_ins(on_filter* f, const on_ins_sample* s, on_reject_reason* why,
                              on_ins_timing* timing) {
  const on_status st = check_ins_values(s, why);
  if (st != ON_OK) return st;
  *timing = ON_INS_NEXT;
  if (!f->have_ins) return ON_OK;
  const int64_t dt_us = time_diff_us(s->utime, f->ins.utime);
  const double dt = (double)dt_us * 1e-6;
  if (dt_us <= 0 && -dt <= (double)f->cfg.max_ins_backstep) { /* duplicate or out of order */
    *why = ON_REJ_TIME_BACKWARDS;
    return ON_ERR_TIME_BACKWARDS;
  }
  const int time_jump = dt_us <= 0 || dt > (double)f->cfg.max_coast_s;
  if (!time_jump) {
    if (dt > (double)f->cfg.max_ins_gap) *timing = ON_INS_GAP;
    const on_ins_fix last = {f->ins.utime, f->ins.lat, f->ins.lon, f->ins.h};
    if (ins_continuous(f, &last, s, dt)) {
      f->jump_count = 0;
      return ON_OK;
    }
  }
  const double dt_c = (double)time_diff_us(s->utime, f->jump_candidate.utime) * 1e-6;
  const int confirms = f->jump_count > 0 && dt_c > 0.0 && dt_c <= (double)f->cfg.max_ins_gap &&
                       ins_continuous(f, &f->jump_candidate, s, dt_c);
  f->jump_count = confirms ? f->jump_count + 1 : 1;
  f->jump_candidate.utime = s->utime;
  f->jump_candidate.lat = s->lat;
  f->jump_candidate.lon = s->lon;
  f->jump_candidate.h = s->h;
  if (f->jump_count < ON_JUMP_CONFIRM) {
    if (!time_jump) {
      *why = ON_REJ_INS_JUMP;
      return ON_ERR_RANGE;
    }
    *why = dt_us <= 0 ? ON_REJ_TIME_BACKWARDS : ON_REJ_TIME_GAP;
    return dt_us <= 0 ? ON_ERR_TIME_BACKWARDS : ON_ERR_TIME_GAP;
  }
  f->jump_count = 0;
  if (!time_jump) f->diag.events[ON_EVT_INS_RESET]++;
  *timing = ON_INS_JUMP;
  return ON_OK;
}

/* The output state across dt [s] by Euler steps (<= 1 s each) of the model's own continuous
 * error dynamics F (on_model_f_build / on_model_f_apply), frozen at sample s. */
static on_status propagate_output(on_filter* f, const on_ins_sample* s, double dt) {
  int32_t steps = (int32_t)ceil(dt / ON_OUT_STEP_MAX_S);
  if (steps < 1) steps = 1;
  if (steps > 4000) steps = 4000; /* dt <= max_coast_s <= 3600 s */
  const on_model_context ctx = {s->lat,
                                s->h,
                                {s->v_ned[0], s->v_ned[1], s->v_ned[2]},
                                {s->f_ned[0], s->f_ned[1], s->f_ned[2]}};
  on_f_rows* fr = &f->work.model.f; /* epoch scratch, not live between calls */
  if (on_model_f_build(&f->cfg, &ctx, fr) != ON_OK) return ON_ERR_NUMERIC; /* F row overflow */
  const on_real h = (on_real)(dt / (double)steps);
  on_real xd[ON_MAX_STATES];
  for (int32_t k = 0; k < steps; ++k) {
    on_model_f_apply(&f->cfg, f->n, fr, f->x_out, xd);
    for (int32_t i = 0; i < f->n; ++i) f->x_out[i] += xd[i] * h;
  }
  return ON_OK;
}

/* Starts over in time at sample s: the covariance time and the specific-force average restart
 * there, the last epoch time is forgotten, and the states are re-anchored at the next epoch. */
static void restart_time(on_filter* f, const on_ins_sample* s) {
  f->epoch_utime = s->utime;
  for (int i = 0; i < 3; ++i) f->f_sum[i] = 0.0;
  f->f_count = 0;
  f->have_epoch_time = 0;
  f->pending_reanchor = 1;
  f->recover_epochs = ON_RECOVER_EPOCHS;
}

on_status on_ins_sample_in(on_filter* f, const on_ins_sample* s) {
  if (!f || !s) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  on_reject_reason why = ON_REJ_RANGE;
  on_ins_timing timing = ON_INS_NEXT;
  const on_status st = validate_ins(f, s, &why, &timing);
  if (st != ON_OK) return reject(f, why, st);
  on_ins_sample in = *s;
  in.lon = wrap_lon(s->lon);
  if (!f->have_ins) {
    f->epoch_utime = in.utime; /* P0 holds at the first INS sample */
  } else if (timing == ON_INS_JUMP) {
    const int64_t dt_us = time_diff_us(in.utime, f->ins.utime);
    if (dt_us <= 0 || (double)dt_us * 1e-6 > (double)f->cfg.max_coast_s)
      f->diag.events[ON_EVT_TIME_JUMP]++;
    restart_time(f, &in);
  } else {
    const double dt = (double)time_diff_us(in.utime, f->ins.utime) * 1e-6;
    if (propagate_output(f, &in, dt) != ON_OK) return reject(f, ON_REJ_NUMERIC, ON_ERR_NUMERIC);
    if (on_clock_output_propagate(&f->clock_out, &f->cfg, dt, &f->work.model.clock) != ON_OK)
      return reject(f, ON_REJ_NUMERIC, ON_ERR_NUMERIC);
    clock_sigma(f);
    new_doppler_count(f);
    if (timing == ON_INS_GAP) {
      f->diag.events[ON_EVT_INS_GAP]++;
      f->recover_epochs = ON_RECOVER_EPOCHS;
    }
  }
  for (int i = 0; i < 3; ++i) f->f_sum[i] += in.f_ned[i];
  f->f_count++;
  f->ins = in;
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
      e->rx_week > ON_LIM_WEEK_MAX || e->rx_tow < 0.0 || e->rx_tow >= ON_SECONDS_PER_WEEK)
    return ON_ERR_RANGE;
  for (int32_t i = 0; i < e->num_channels; ++i) {
    const on_channel* c = &e->ch[i];
    const double v[3] = {c->pr, c->prr, c->cn0};
    if (!finite_n(v, 3)) {
      *why = ON_REJ_NONFINITE;
      return ON_ERR_NONFINITE;
    }
    if (c->prn < 1 || c->prn > ON_MAX_SV || c->pr < ON_LIM_PR_MIN_M || c->pr > ON_LIM_PR_MAX_M ||
        fabs(c->prr) > ON_LIM_PRR_MPS || c->cn0 < 0.0 || c->cn0 > ON_LIM_CN0_MAX_DBHZ)
      return ON_ERR_RANGE;
    for (int32_t j = 0; j < i; ++j)
      if (e->ch[j].prn == c->prn) {
        *why = ON_REJ_DUPLICATE_PRN;
        return ON_ERR_DUPLICATE_PRN;
      }
  }
  if (f->have_epoch_time && time_diff_us(e->utime, f->last_epoch_utime) <= 0) {
    *why = ON_REJ_TIME_BACKWARDS;
    return ON_ERR_TIME_BACKWARDS;
  }
  if (fabs((double)time_diff_us(e->utime, f->ins.utime)) * 1e-6 > (double)f->cfg.max_epoch_lag) {
    *why = ON_REJ_TIME_GAP;
    return ON_ERR_TIME_GAP;
  }
  return ON_OK;
}

/* Predicted range/rate (IS-GPS-200 20.3.3.4.3: light time, Sagnac), linearised about the
 * corrected position and velocity (INS minus the current error estimate), not the raw INS
 * output: the measurement rows stay INS-relative (z = H x + v, x = INS errors), but their
 * second-order terms, which grow with the INS drift, vanish. They matter for the range rate:
 * a position error dr turns the line of sight by dr / rho, so a free INS drifting 2 km
 * (an hour static, 0.01 deg/h gyros) would bias each satellite's predicted rate by up to
 * |v_sat| dr / rho = 3 km/s x 2 km / 20,000 km = 0.3 m/s. Hence
 *   z_pr  = pr  - (rho(r^) - c dt_sv)      + u . x_r     (x_r: NED position error, down = -h)
 *   z_prr = prr - (rate(r^, v^) - c dt_sv') + u . x_v,
 * which equal pr - rho(r_ins) + ... to first order and are exact at r^ = r_true. */
/* Kept out of line: its locals then live only while a channel is computed, not through the
 * whole epoch (on_gnss_epoch_in's frame is on the worst-case stack path, 2 KiB target). */
#if defined(__GNUC__)
#define ON_OUT_OF_LINE __attribute__((noinline))
#else
#define ON_OUT_OF_LINE
#endif
static ON_OUT_OF_LINE on_status channel_geometry(const on_filter* f, const on_gnss_epoch* e,
                                                 const on_channel* c, on_geometry* out) {
  const on_ephemeris* eph = &f->eph->eph[c->prn];
  const on_ins_sample* s = &f->ins;
  on_local_earth le;
  on_local_earth_at(s->lat, s->h, &le);
  const double xr[3] = {(double)f->x[ON_S_RN], (double)f->x[ON_S_RE], -(double)f->x[ON_S_H]};
  const double xv[3] = {(double)f->x[ON_S_VN], (double)f->x[ON_S_VE], (double)f->x[ON_S_VD]};
  const double lat = s->lat - xr[0] / le.rm;
  const double lon = wrap_lon(s->lon - xr[1] / (le.rn * le.cos_lat));
  double ru[3], cen[9];
  on_geodetic_to_ecef(lat, lon, s->h + xr[2], ru);
  on_ecef_to_ned(lat, lon, cen);
  double vu[3];
  for (int i = 0; i < 3; ++i)
    vu[i] = cen[i] * (s->v_ned[0] - xv[0]) + cen[3 + i] * (s->v_ned[1] - xv[1]) +
            cen[6 + i] * (s->v_ned[2] - xv[2]);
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
  double ux = 0.0, uv = 0.0;
  for (int i = 0; i < 3; ++i) {
    ux += out->u_ned[i] * xr[i];
    uv += out->u_ned[i] * xv[i];
  }
  out->z_pr = c->pr - (rho - ON_C * sat.clock) + ux;
  out->z_prr = c->prr - (rate - ON_C * sat.clock_rate) + uv;
  return ON_OK;
}

/* One discretisation step of dt [s]: covariance and estimate. */
static on_status propagate_step(on_filter* f, const on_model_context* ctx, double dt) {
  on_status st = on_model_discretize(&f->cfg, f->n, ctx, dt, &f->clock, &f->work.model, &f->model);
  if (st != ON_OK) return st;
  st = on_ud_time_update(&f->ud, f->n, ON_MODEL_DYN_SPLIT, ON_MODEL_DYN_STATES, f->model.phi,
                         f->model.noise, f->model.nq, &f->work.ud);
  if (st != ON_OK) return st;
  ON_PROFILE_MARK(ON_PROF_STATE_PROP);
  on_real* xn = f->scratch_k; /* the gain scratch is free between updates (keeps the stack) */
  for (int32_t i = 0; i < f->n; ++i) xn[i] = on_sparse_dot(&f->model.phi[i], f->x);
  for (int32_t i = 0; i < f->n; ++i) f->x[i] = xn[i];
  return ON_OK;
}

on_status on_propagate(on_filter* f) {
  if (!f) return ON_ERR_NULL;
  if (!f->initialized || !f->have_ins) return ON_ERR_NOT_INIT;
  const double dt = (double)time_diff_us(f->ins.utime, f->epoch_utime) * 1e-6;
  if (!(dt > 0.0)) return ON_OK;
  on_model_context ctx;
  ctx.lat = f->ins.lat;
  ctx.h = f->ins.h;
  for (int i = 0; i < 3; ++i) {
    ctx.v_ned[i] = f->ins.v_ned[i];
    ctx.f_ned[i] = f->f_count > 0 ? f->f_sum[i] / (double)f->f_count : f->ins.f_ned[i];
  }
  /* Intervals longer than one discretisation step (a GNSS outage, a bridged gap) go in equal
   * sub-steps, so the truncated series of Phi stays accurate. */
  int32_t steps = (int32_t)ceil(dt / ON_PROP_STEP_MAX_S);
  if (steps < 1) steps = 1;
  if (steps > ON_PROP_SUBSTEPS_MAX) return ON_ERR_TIME_GAP; /* the caller re-anchors instead */
  const double h = dt / (double)steps;
  for (int32_t k = 0; k < steps; ++k) {
    const on_status st = propagate_step(f, &ctx, h);
    if (st != ON_OK) return st;
  }
  f->epoch_utime = f->ins.utime;
  for (int i = 0; i < 3; ++i) f->f_sum[i] = 0.0;
  f->f_count = 0;
  return ON_OK;
}

void on_begin_epoch(on_filter* f) {
  f->diag.num_meas = 0;
  f->diag.nis = ON_R(0.0);
}

/* Pseudo-range noise variance [m^2] of a satellite seen along u_ned (unit line of sight, NED):
 * r_pr^2, or with elevation weighting r_pr^2 (1 + 1 / sin^2 el) / 2 (sin el = -u_down, kept
 * >= sin 2 deg so a satellite at the horizon stays finite). */
static on_real pr_variance(const on_config* cfg, const double u_ned[3]) {
  const double r2 = (double)cfg->r_pr * (double)cfg->r_pr;
  if (!cfg->pr_elevation_weight) return (on_real)r2;
  double se = -u_ned[2];
  if (se < 0.0349) se = 0.0349;
  return (on_real)(0.5 * r2 * (1.0 + 1.0 / (se * se)));
}

int32_t on_range_bias_state(const on_filter* f, int32_t prn) {
  if (!f || prn < 1 || prn > ON_MAX_SV) return -1;
  for (int32_t k = 0; k < f->n - f->rb0; ++k)
    if (f->bias_prn[k] == prn) return f->rb0 + k;
  return -1;
}

static int32_t in_list(const int32_t* v, int32_t n, int32_t x) {
  for (int32_t i = 0; i < n; ++i)
    if (v[i] == x) return 1;
  return 0;
}

/* Slot k back to the prior: estimate 0, variance sigma_r^2, no correlation. */
static on_status reset_slot(on_filter* f, int32_t k) {
  const on_real var = f->cfg.range_bias_sigma * f->cfg.range_bias_sigma;
  const on_status st = on_ud_reset_state(&f->ud, f->n, f->rb0 + k, var, &f->work.ud);
  if (st != ON_OK) return st;
  f->x[f->rb0 + k] = ON_R(0.0);
  f->x_out[f->rb0 + k] = ON_R(0.0);
  return ON_OK;
}

on_status on_range_bias_follow(on_filter* f, const int32_t* prns, int32_t num) {
  if (!f || (!prns && num > 0)) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  const int32_t slots = f->n - f->rb0;
  if (slots == 0) return ON_OK;
  if (num < 0 || num > slots) return ON_ERR_RANGE;
  for (int32_t i = 0; i < num; ++i)
    if (prns[i] < 1 || prns[i] > ON_MAX_SV || in_list(prns, i, prns[i])) return ON_ERR_RANGE;
  const int32_t dop = on_config_doppler_state(&f->cfg);
  if (dop >= 0) { /* a new Doppler count: its common clock noise is drawn afresh */
    const on_real s0 = on_config_initial_sigma(&f->cfg, dop);
    const on_status st = on_ud_reset_state(&f->ud, f->n, dop, s0 * s0, &f->work.ud);
    if (st != ON_OK) return st;
    f->x[dop] = ON_R(0.0);
    f->x_out[dop] = ON_R(0.0);
  }
  for (int32_t k = 0; k < slots; ++k) { /* leaving: its state is removed (reset, released) */
    if (f->bias_prn[k] == 0 || in_list(prns, num, f->bias_prn[k])) continue;
    const on_status st = reset_slot(f, k);
    if (st != ON_OK) return st;
    f->bias_prn[k] = 0;
  }
  for (int32_t i = 0; i < num; ++i) { /* entering: a free slot, with the prior */
    if (on_range_bias_state(f, prns[i]) >= 0) continue;
    int32_t k = 0;
    while (k < slots && f->bias_prn[k] != 0) ++k;
    if (k == slots) return ON_ERR_RANGE; /* not reachable: num <= slots */
    const on_status st = reset_slot(f, k);
    if (st != ON_OK) return st;
    f->bias_prn[k] = prns[i];
  }
  return ON_OK;
}

/* on_update_scalar, also reporting the diagnostics row it wrote (-1 = none). */
static on_status update_scalar_row(on_filter* f, int32_t prn, int32_t type, const double u_ned[3],
                                   double z, int32_t* row) {
  *row = -1;
  if (!f || !u_ned) return ON_ERR_NULL;
  if (!f->initialized) return ON_ERR_NOT_INIT;
  if (f->diag.num_meas >= ON_MAX_MEAS) return ON_ERR_BUFFER;
  if (type != ON_MEAS_PR && type != ON_MEAS_PRR) return reject(f, ON_REJ_CONFIG, ON_ERR_CONFIG);
  if (!isfinite(z) || !finite_n(u_ned, 3)) return reject(f, ON_REJ_NONFINITE, ON_ERR_NONFINITE);
  if (type == ON_MEAS_PR) {
    const int32_t bias_col = on_range_bias_state(f, prn);
    if (f->n > f->nb && bias_col < 0) /* every pseudo-range needs its satellite's slot */
      return reject(f, ON_REJ_CONFIG, ON_ERR_CONFIG);
    on_model_h_pr(&f->cfg, f->n, u_ned, bias_col, &f->scratch_h);
  } else {
    on_model_h_prr(&f->cfg, f->n, u_ned, &f->scratch_h);
  }
  const on_real r2 = type == ON_MEAS_PR ? pr_variance(&f->cfg, u_ned) : f->cfg.r_prr * f->cfg.r_prr;
  const on_sparse_row* h = &f->scratch_h;
  const on_real nu = (on_real)z - on_sparse_dot(h, f->x);
  const on_real s = on_ud_innovation_variance(&f->ud, f->n, h, r2, f->scratch_f, f->scratch_v);
  on_diagnostics* d = &f->diag;
  const int32_t k = d->num_meas++;
  *row = k;
  d->meas_prn[k] = prn;
  d->meas_type[k] = type;
  d->meas_z[k] = (on_real)z;
  for (int i = 0; i < 3; ++i) d->meas_los[k][i] = (on_real)u_ned[i];
  d->innovation[k] = nu;
  d->innovation_sigma[k] = (on_real)sqrt((double)s);
  d->accepted[k] = 0;
  d->meas_test[k] = 0.0f;
  if (!isfinite((double)nu) || !(s > ON_R(0.0))) {
    d->rejected[ON_REJ_NUMERIC]++;
    return ON_ERR_NUMERIC;
  }
  if (nu * nu > f->cfg.gate_chi2 * s) {
    d->rejected[type == ON_MEAS_PR ? ON_REJ_GATE_PR : ON_REJ_GATE_PRR]++;
    return ON_OK; /* rejected by the gate: counted, the estimate is untouched */
  }
  const on_status st =
      on_ud_scalar_update(&f->ud, f->n, f->x, nu, r2, f->scratch_f, f->scratch_v, f->scratch_k);
  if (st != ON_OK) {
    d->rejected[failure_reason(st)]++;
    return st;
  }
  d->accepted[k] = 1;
  d->nis += nu * nu / s;
  return ON_OK;
}

on_status on_update_scalar(on_filter* f, int32_t prn, int32_t type, const double u_ned[3],
                           double z) {
  int32_t row = -1;
  return update_scalar_row(f, prn, type, u_ned, z, &row);
}

/* Median of n <= ON_MAX_CHANNELS values (insertion sort of a copy). */
static double median_of(const double* v, int32_t n) {
  double w[ON_MAX_CHANNELS] = {0.0};
  if (n <= 0 || n > ON_MAX_CHANNELS) return 0.0;
  for (int32_t i = 0; i < n; ++i) {
    int32_t j = i;
    for (; j > 0 && w[j - 1] > v[i]; --j) w[j] = w[j - 1];
    w[j] = v[i];
  }
  return (n % 2) ? w[n / 2] : 0.5 * (w[n / 2 - 1] + w[n / 2]);
}

static int is_nav_state(int32_t i) {
  return i <= ON_S_VD || (i >= ON_S_B && i < ON_MAX_BASE_STATES);
}

/* Re-anchor (docs/firmware.md "Faults and recovery"): position, velocity and the clock states
 * restart from the data with their initial sigma times 4^level; the clock phase from the
 * median pseudo-range innovation and the frequency from the median range-rate innovation
 * (robust to one bad satellite); the other states (attitude, baro, gyro and accelerometer
 * biases) keep their estimate and at least their initial sigma; all correlations are dropped
 * (U = I). Needs 4 pseudo-ranges; otherwise it stays pending. */
static void reanchor(on_filter* f, const int32_t* sel, int32_t num_sel) {
  double zb[ON_MAX_CHANNELS], zd[ON_MAX_CHANNELS];
  int32_t nb = 0, nd = 0;
  for (int32_t k = 0; k < num_sel; ++k) {
    const on_geometry* g = &f->geo[sel[k]];
    if (g->flags & ON_CH_PR_VALID) zb[nb++] = g->z_pr;
    if (g->flags & ON_CH_PRR_VALID) zd[nd++] = g->z_prr;
  }
  if (nb < 4) return;
  double scale = 1.0;
  for (int32_t l = 0; l < f->reanchor_level && l < ON_REANCHOR_MAX_LEVEL; ++l) scale *= 4.0;
  on_real sigma[ON_MAX_STATES];
  for (int32_t i = 0; i < f->n; ++i) {
    if (i >= f->nb) { /* ionosphere, range biases: their prior (slots keep their satellites) */
      sigma[i] = on_config_initial_sigma(&f->cfg, i);
      f->x[i] = ON_R(0.0);
      continue;
    }
    const double p0 = (double)f->cfg.p0_sigma[i];
    if (is_nav_state(i)) {
      sigma[i] = (on_real)(p0 * scale);
      f->x[i] = ON_R(0.0);
    } else {
      const double var = (double)on_ud_variance(&f->ud, f->n, i);
      sigma[i] = (on_real)(var > p0 * p0 ? sqrt(var) : p0);
    }
  }
  f->x[ON_S_B] = (on_real)median_of(zb, nb);
  if (nd > 0) f->x[ON_S_D] = (on_real)median_of(zd, nd);
  on_ud_init_diag(&f->ud, f->n, sigma);
  for (int32_t i = 0; i < f->n; ++i) f->x_out[i] = f->x[i];
  on_fde_init(&f->fde);
  f->pending_reanchor = 0;
  f->diverge_epochs = 0;
  f->recover_epochs = ON_RECOVER_EPOCHS;
  f->diag.events[ON_EVT_REANCHOR]++;
}

/* The range-bias slots follow the epoch's selected set (out of line: its PRN list is not on
 * the epoch's stack frame). */
static ON_OUT_OF_LINE on_status follow_selection(on_filter* f, const int32_t* sel,
                                                 int32_t num_sel) {
  if (f->n == f->nb) return ON_OK;
  int32_t prns[ON_MAX_CHANNELS];
  for (int32_t k = 0; k < num_sel; ++k) prns[k] = f->geo[sel[k]].prn;
  return on_range_bias_follow(f, prns, num_sel);
}

/* Pre-fit integrity test of the used set (on_integrity.h): normalised PR innovations and the
 * position rows of each satellite's gain, then detection and exclusion. Returns the number of
 * tested satellites (the entries of f->work.fde). */
static int32_t integrity_prefit(on_filter* f, const int32_t* sel, int32_t num_sel) {
  int32_t m = 0;
  for (int32_t k = 0; k < num_sel; ++k) {
    const on_geometry* g = &f->geo[sel[k]];
    if (!(g->flags & ON_CH_PR_VALID)) continue;
    on_model_h_pr(&f->cfg, f->n, g->u_ned, on_range_bias_state(f, g->prn), &f->scratch_h);
    const on_real nu = (on_real)g->z_pr - on_sparse_dot(&f->scratch_h, f->x);
    const on_real sv = on_ud_innovation_variance(
        &f->ud, f->n, &f->scratch_h, pr_variance(&f->cfg, g->u_ned), f->scratch_f, f->scratch_v);
    if (!isfinite((double)nu) || !(sv > ON_R(0.0))) continue;
    /* Gain rows K_r = (U D U' h')_r / S = (U v)_r / S for north, east, altitude. */
    on_real kr[3];
    for (int32_t r_i = 0; r_i < 3; ++r_i) {
      on_real acc = ON_R(0.0);
      for (int32_t j = r_i; j < f->n; ++j) acc += f->ud.u[r_i][j] * f->scratch_v[j];
      kr[r_i] = acc / sv;
    }
    on_fde_meas* q = &f->work.fde[m++];
    q->prn = g->prn;
    q->s = sv;
    q->w = nu / (on_real)sqrt((double)sv);
    q->k_h = (on_real)sqrt((double)(kr[0] * kr[0] + kr[1] * kr[1]));
    q->k_v = kr[2];
    q->q = ON_R(0.0);
    q->w_rate = (on_real)NAN;
    if (g->flags & ON_CH_PRR_VALID) {
      on_model_h_prr(&f->cfg, f->n, g->u_ned, &f->scratch_h);
      const on_real rr = f->cfg.r_prr;
      const on_real nur = (on_real)g->z_prr - on_sparse_dot(&f->scratch_h, f->x);
      const on_real sr = on_ud_innovation_variance(&f->ud, f->n, &f->scratch_h, rr * rr,
                                                   f->scratch_f, f->scratch_v);
      if (isfinite((double)nur) && sr > ON_R(0.0)) q->w_rate = nur / (on_real)sqrt((double)sr);
    }
  }
  const on_fde_config fc = {f->cfg.fde_window, f->cfg.fde_threshold, f->cfg.fde_readmit,
                            f->cfg.fde_min_exclude};
  on_fde_result res;
  if (on_fde_epoch(&f->fde, &fc, f->work.fde, m, &res) != ON_OK) return 0;
  on_diagnostics* d = &f->diag;
  if (res.detected) d->events[ON_EVT_FAULT_DETECTED]++;
  if (res.excluded_prn) d->events[ON_EVT_FAULT_EXCLUDED]++;
  if (res.unexcluded) d->events[ON_EVT_FAULT_UNEXCLUDED]++;
  f->fault_flag = res.unexcluded;
  d->num_excluded = 0;
  for (int32_t i = 0; i < m; ++i)
    if (on_fde_excluded(&f->fde, f->work.fde[i].prn))
      d->excluded_prn[d->num_excluded++] = f->work.fde[i].prn;
  d->excluded_fault += d->num_excluded;
  return m;
}

/* Adaptive frequency noise (on_adaptive.h): the epoch's common-mode pre-fit range-rate
 * statistic through the CUSUM; on an alarm with adaptation on, the frequency state's variance
 * grows by the squared common-mode innovation (at least its predicted variance) before the
 * epoch's updates. Out of line: its rows stay off the epoch's stack frame. */
static ON_OUT_OF_LINE on_status adapt_frequency(on_filter* f, const int32_t* sel, int32_t num_sel) {
  on_diagnostics* d = &f->diag;
  d->freq_test = ON_R(0.0);
  d->freq_alarm = 0;
  double u_mean[3] = {0.0, 0.0, 0.0}, z_mean = 0.0;
  int32_t m = 0;
  for (int32_t k = 0; k < num_sel; ++k) {
    const on_geometry* g = &f->geo[sel[k]];
    if (!(g->flags & ON_CH_PRR_VALID) || on_fde_excluded(&f->fde, g->prn)) continue;
    for (int i = 0; i < 3; ++i) u_mean[i] += g->u_ned[i];
    z_mean += g->z_prr;
    ++m;
  }
  if (m == 0) return ON_OK;
  for (int i = 0; i < 3; ++i) u_mean[i] /= (double)m;
  z_mean /= (double)m;
  /* the mean row: the velocity part is the mean line of sight, the clock part is shared */
  on_model_h_prr(&f->cfg, f->n, u_mean, &f->scratch_h);
  const on_real nu = (on_real)z_mean - on_sparse_dot(&f->scratch_h, f->x);
  const on_real r2 = f->cfg.r_prr * f->cfg.r_prr / (on_real)m;
  const on_real sv =
      on_ud_innovation_variance(&f->ud, f->n, &f->scratch_h, r2, f->scratch_f, f->scratch_v);
  if (!isfinite((double)nu) || !(sv > ON_R(0.0))) return ON_OK; /* no statistic this epoch */
  d->freq_test = nu / (on_real)sqrt((double)sv);
  d->freq_alarm =
      on_cusum_step(&f->freq_cusum, d->freq_test, f->cfg.adapt_drift, f->cfg.adapt_threshold);
  d->freq_cusum = on_cusum_value(&f->freq_cusum);
  if (!d->freq_alarm) return ON_OK;
  d->events[ON_EVT_FREQ_ALARM]++;
  if (!f->cfg.adapt_freq) return ON_OK;
  const on_real dq = nu * nu > sv ? nu * nu : sv; /* [(m/s)^2] the step the innovation shows */
  return on_ud_add_state_noise(&f->ud, f->n, ON_S_D, dq, f->scratch_f, f->scratch_v);
}

static on_real test_of(const on_filter* f, int32_t m, int32_t prn) {
  for (int32_t i = 0; i < m; ++i)
    if (f->work.fde[i].prn == prn) return f->work.fde[i].q;
  return ON_R(0.0);
}

static void protection_levels(on_filter* f, int32_t m) {
  const on_ud* ud = &f->ud;
  on_real p_ne = ON_R(0.0);
  for (int32_t k = 1; k < f->n; ++k) p_ne += ud->u[0][k] * ud->d[k] * ud->u[1][k];
  on_protection_levels(on_ud_variance(ud, f->n, ON_S_RN), p_ne, on_ud_variance(ud, f->n, ON_S_RE),
                       on_ud_variance(ud, f->n, ON_S_H), f->cfg.pl_k_h, f->cfg.pl_k_v,
                       f->cfg.fde_threshold, f->work.fde, m, &f->fde, &f->sol.hpl, &f->sol.vpl);
}

/* Divergence watch and the recovery count after an epoch's updates. */
static void after_updates(on_filter* f, int32_t pr_tried, int32_t pr_gated, int32_t pr_accepted) {
  if (pr_tried >= 3 && 2 * pr_gated > pr_tried) {
    if (++f->diverge_epochs >= ON_DIVERGE_EPOCHS) {
      f->diag.events[ON_EVT_DIVERGENCE]++;
      f->pending_reanchor = 1;
      if (f->reanchor_level < ON_REANCHOR_MAX_LEVEL) f->reanchor_level++;
      f->diverge_epochs = 0;
    }
  } else if (pr_accepted > 0) {
    f->diverge_epochs = 0;
  }
  if (pr_accepted > 0) f->last_update_utime = f->ins.utime;
  if (pr_accepted >= 4 && !f->pending_reanchor && f->recover_epochs > 0)
    if (--f->recover_epochs == 0) f->reanchor_level = 0;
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
  on_geometry* geo = f->geo;   /* per-epoch scratch lives in the filter (keeps the stack small) */
  double(*u)[3] = f->work.los; /* selection input: dead once the propagation starts */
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
    if (eph->health != 0) { /* not an input error: the satellite says so itself */
      f->diag.excluded_unhealthy++;
      continue;
    }
    const on_status gst = channel_geometry(f, e, c, &geo[m]);
    if (gst != ON_OK) {
      f->diag.rejected[gst == ON_ERR_EPHEMERIS_STALE ? ON_REJ_EPHEMERIS_STALE : ON_REJ_GEOMETRY]++;
      continue;
    }
    for (int j = 0; j < 3; ++j) u[m][j] = geo[m].u_ned[j];
    ++m;
  }
  int32_t sel[ON_MAX_CHANNELS];
  int32_t num_sel = 0;
  double gdop = 0.0;
  ON_PROFILE_MARK(ON_PROF_SELECTION);
  if (m == 0) {
    f->sol.status = (int32_t)ON_ERR_TOO_FEW_SV;
    return ON_ERR_TOO_FEW_SV;
  }
  if (m < 4) { /* tightly coupled: fewer than 4 still update the filter (GDOP undefined: 0) */
    for (int32_t i = 0; i < m; ++i) sel[i] = i;
    num_sel = m;
  } else {
    st = on_select_best_gdop((const double(*)[3])u, m, f->cfg.num_select, sel, &num_sel, &gdop);
    if (st != ON_OK) {
      f->sol.status = (int32_t)st;
      return st;
    }
  }
  if ((double)time_diff_us(f->ins.utime, f->epoch_utime) * 1e-6 > (double)f->cfg.max_coast_s) {
    f->diag.events[ON_EVT_GNSS_GAP]++; /* bridged in sub-steps; health degraded a while */
    f->recover_epochs = ON_RECOVER_EPOCHS;
  }
  st = on_propagate(f);
  if (st == ON_ERR_TIME_GAP) { /* beyond what propagation bridges: start over from the data */
    f->epoch_utime = f->ins.utime;
    for (int i = 0; i < 3; ++i) f->f_sum[i] = 0.0;
    f->f_count = 0;
    f->pending_reanchor = 1;
  } else if (st != ON_OK) {
    return reject(f, failure_reason(st), st);
  }

  ON_PROFILE_MARK(ON_PROF_UPDATES);
  on_diagnostics* d = &f->diag;
  on_begin_epoch(f);
  d->num_used_prn = num_sel;
  d->gdop = (on_real)gdop;
  if (f->pending_reanchor) reanchor(f, sel, num_sel);
  st = follow_selection(f, sel, num_sel);
  if (st != ON_OK) return reject(f, failure_reason(st), st);
  ON_PROFILE_MARK(ON_PROF_INTEGRITY);
  const int32_t tested = integrity_prefit(f, sel, num_sel);
  st = adapt_frequency(f, sel, num_sel);
  if (st != ON_OK) return reject(f, failure_reason(st), st);
  ON_PROFILE_MARK(ON_PROF_UPDATES);
  int32_t pr_tried = 0, pr_gated = 0, pr_accepted = 0;
  for (int32_t k = 0; k < num_sel; ++k) {
    const on_geometry* g = &geo[sel[k]];
    d->used_prn[k] = g->prn;
    if (on_fde_excluded(&f->fde, g->prn)) continue;
    const on_real q = test_of(f, tested, g->prn);
    int32_t row = -1;
    if (g->flags & ON_CH_PR_VALID) {
      (void)update_scalar_row(f, g->prn, ON_MEAS_PR, g->u_ned, g->z_pr, &row);
      if (row >= 0) {
        d->meas_test[row] = (float)q;
        ++pr_tried;
        pr_accepted += d->accepted[row];
        pr_gated += !d->accepted[row];
      }
    }
    if (g->flags & ON_CH_PRR_VALID) {
      (void)update_scalar_row(f, g->prn, ON_MEAS_PRR, g->u_ned, g->z_prr, &row);
      if (row >= 0) d->meas_test[row] = (float)q;
    }
  }
  after_updates(f, pr_tried, pr_gated, pr_accepted);
  for (int32_t i = 0; i < f->n; ++i) f->x_out[i] = f->x[i];
  f->have_epoch = 1;
  f->have_epoch_time = 1;
  f->last_epoch_utime = e->utime;
  d->epochs++;
  d->utime = e->utime;
  d->status = ON_OK;
  ON_PROFILE_MARK(ON_PROF_OUTPUT);
  update_sigma(f);
  protection_levels(f, tested);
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
