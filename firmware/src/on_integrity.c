#include "oscnav/on_integrity.h"

#include <math.h>

void on_fde_init(on_fde_state* st) {
  for (int32_t p = 0; p <= ON_MAX_SV; ++p) {
    for (int32_t c = 0; c < 2; ++c) {
      st->count[c][p] = 0;
      st->head[c][p] = 0;
      for (int32_t k = 0; k < ON_FDE_WINDOW_MAX; ++k) st->w[c][p][k] = 0.0f;
    }
    st->excluded[p] = 0u;
    st->seen[p] = 0u;
  }
}

static on_real abs_r(on_real v) { return v < ON_R(0.0) ? -v : v; }

/* Pushes w into ring c of the satellite and returns the step statistic: the largest
 * |sum of the last j| / sqrt(j) over j = 1..count, signed; *full gets |sum of all| / sqrt(window)
 * (0 until the ring is full). */
static on_real window_statistic(on_fde_state* st, int32_t c, int32_t prn, int32_t window, on_real w,
                                on_real* full) {
  st->w[c][prn][st->head[c][prn]] = (float)w;
  st->head[c][prn] = (int8_t)((st->head[c][prn] + 1) % window);
  if (st->count[c][prn] < window) st->count[c][prn]++;
  double sum = 0.0, best = 0.0;
  int32_t slot = st->head[c][prn];
  for (int32_t j = 1; j <= st->count[c][prn]; ++j) { /* newest first */
    slot = (slot + window - 1) % window;
    sum += (double)st->w[c][prn][slot];
    const double q = sum / sqrt((double)j);
    if (fabs(q) > fabs(best)) best = q;
  }
  *full = st->count[c][prn] == window ? (on_real)fabs(sum / sqrt((double)window)) : ON_R(1e30);
  return (on_real)best;
}

static void forget(on_fde_state* st, int32_t c, int32_t prn) {
  st->count[c][prn] = 0;
  st->head[c][prn] = 0;
}

on_status on_fde_epoch(on_fde_state* st, const on_fde_config* cfg, on_fde_meas* meas, int32_t m,
                       on_fde_result* out) {
  if (!st || !cfg || !meas || !out) return ON_ERR_NULL;
  if (m < 0 || m > ON_MAX_CHANNELS || cfg->window < 1 || cfg->window > ON_FDE_WINDOW_MAX)
    return ON_ERR_RANGE;
  for (int32_t i = 0; i < m; ++i)
    if (meas[i].prn < 1 || meas[i].prn > ON_MAX_SV || !isfinite((double)meas[i].w) ||
        isinf((double)meas[i].w_rate))
      return ON_ERR_RANGE;
  out->detected = 0;
  out->excluded_prn = 0;
  out->unexcluded = 0;
  out->num_excluded = 0;
  /* A satellite not measured this epoch starts its window again (a gap breaks the sequence). */
  for (int32_t p = 0; p <= ON_MAX_SV; ++p) st->seen[p] = 0u;
  for (int32_t i = 0; i < m; ++i) st->seen[meas[i].prn] = 1u;
  for (int32_t p = 1; p <= ON_MAX_SV; ++p)
    if (!st->seen[p]) {
      forget(st, 0, p);
      forget(st, 1, p);
      st->excluded[p] = 0u;
    }
  int32_t remaining = 0;
  for (int32_t i = 0; i < m; ++i) {
    const int32_t prn = meas[i].prn;
    on_real full_pr = ON_R(0.0), full_rate = ON_R(0.0);
    on_real q = window_statistic(st, 0, prn, cfg->window, meas[i].w, &full_pr);
    if (isnan((double)meas[i].w_rate)) { /* no range rate: its sequence starts again */
      forget(st, 1, prn);
    } else {
      const on_real qr = window_statistic(st, 1, prn, cfg->window, meas[i].w_rate, &full_rate);
      if (abs_r(qr) > abs_r(q)) q = qr;
    }
    meas[i].q = q;
    if (st->excluded[prn] && full_pr < cfg->readmit && full_rate < cfg->readmit)
      st->excluded[prn] = 0u; /* the fault has cleared over a full window */
    if (st->excluded[prn])
      out->num_excluded++;
    else
      remaining++;
  }
  /* The worst flagged satellite among those still in use, and whether there is a second. */
  int32_t worst = -1, flagged = 0;
  for (int32_t i = 0; i < m; ++i) {
    if (st->excluded[meas[i].prn] || !(abs_r(meas[i].q) > cfg->threshold)) continue;
    ++flagged;
    if (worst < 0 || abs_r(meas[i].q) > abs_r(meas[worst].q)) worst = i;
  }
  if (worst < 0) return ON_OK;
  out->detected = 1;
  if (remaining - 1 >= cfg->min_exclude) {
    st->excluded[meas[worst].prn] = 1u;
    out->excluded_prn = meas[worst].prn;
    out->num_excluded++;
    if (flagged > 1) out->unexcluded = 1; /* one exclusion per epoch; the rest stays flagged */
  } else {
    out->unexcluded = 1;
  }
  return ON_OK;
}

void on_protection_levels(on_real p_nn, on_real p_ne, on_real p_ee, on_real p_hh, on_real k_h,
                          on_real k_v, on_real threshold, const on_fde_meas* meas, int32_t m,
                          const on_fde_state* st, double* hpl, double* vpl) {
  /* Major semi-axis of the 2 x 2 horizontal covariance: its largest eigenvalue. */
  const double a = (double)p_nn, b = (double)p_ne, c = (double)p_ee;
  const double half_diff = 0.5 * (a - c);
  const double lam = 0.5 * (a + c) + sqrt(half_diff * half_diff + b * b);
  const double sig_major = lam > 0.0 ? sqrt(lam) : 0.0;
  const double sig_v = (double)p_hh > 0.0 ? sqrt((double)p_hh) : 0.0;
  double fault_h = 0.0, fault_v = 0.0;
  for (int32_t i = 0; i < m; ++i) {
    if (st->excluded[meas[i].prn] || !(meas[i].s > ON_R(0.0))) continue;
    const double lim = (double)threshold * sqrt((double)meas[i].s);
    const double fh = fabs((double)meas[i].k_h) * lim, fv = fabs((double)meas[i].k_v) * lim;
    if (fh > fault_h) fault_h = fh;
    if (fv > fault_v) fault_v = fv;
  }
  *hpl = (double)k_h * sig_major + fault_h;
  *vpl = (double)k_v * sig_v + fault_v;
}
