#include "oscnav/on_integrity.h"

#include <math.h>

void on_fde_init(on_fde_state* st) {
  for (int32_t p = 0; p <= ON_MAX_SV; ++p) {
    st->count[p] = 0;
    st->head[p] = 0;
    st->excluded[p] = 0u;
    st->seen[p] = 0u;
    for (int32_t k = 0; k < ON_FDE_WINDOW_MAX; ++k) st->w[p][k] = 0.0f;
  }
}

/* Pushes w into the satellite's ring and returns sum(w) / sqrt(count). */
static on_real window_statistic(on_fde_state* st, int32_t prn, int32_t window, on_real w) {
  st->w[prn][st->head[prn]] = (float)w;
  st->head[prn] = (int8_t)((st->head[prn] + 1) % window);
  if (st->count[prn] < window) st->count[prn]++;
  double sum = 0.0;
  for (int32_t k = 0; k < st->count[prn]; ++k) sum += (double)st->w[prn][k];
  return (on_real)(sum / sqrt((double)st->count[prn]));
}

static on_real abs_r(on_real v) { return v < ON_R(0.0) ? -v : v; }

on_status on_fde_epoch(on_fde_state* st, const on_fde_config* cfg, on_fde_meas* meas, int32_t m,
                       on_fde_result* out) {
  if (!st || !cfg || !meas || !out) return ON_ERR_NULL;
  if (m < 0 || m > ON_MAX_CHANNELS || cfg->window < 1 || cfg->window > ON_FDE_WINDOW_MAX)
    return ON_ERR_RANGE;
  for (int32_t i = 0; i < m; ++i)
    if (meas[i].prn < 1 || meas[i].prn > ON_MAX_SV || !isfinite((double)meas[i].w))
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
      st->count[p] = 0;
      st->head[p] = 0;
      st->excluded[p] = 0u;
    }
  int32_t remaining = 0;
  for (int32_t i = 0; i < m; ++i) {
    const int32_t prn = meas[i].prn;
    meas[i].q = window_statistic(st, prn, cfg->window, meas[i].w);
    if (st->excluded[prn] && st->count[prn] == cfg->window && abs_r(meas[i].q) < cfg->readmit)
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
