/* The clock block's exact discretisation (Van Loan, Brown & Hwang 3.9) and the other
 * per-interval constants of the model (baro, range-bias and ionosphere Markov steps). */
#include <math.h>

#include "on_model_internal.h"

#define NC ON_CLOCK_STATES
#define NV (2 * ON_CLOCK_STATES)

/* Every matrix of the Van Loan exponential (M, its powers, the partial sums, their squares)
 * has the block form [[U, F], [0, L]]: U upper and L lower triangular 5 x 5 (-A dt and A' dt
 * with A upper triangular, on_model_clock_continuous), F full. Entry (i, j) of a product of two
 * such matrices sums l only where neither factor is structurally zero; the terms left out are exact
 * zeros, and a sum that starts at +0 is unchanged by adding a zero of either sign, so the
 * result is bit for bit the full 10 x 10 product's (220 of its 1,000 multiply-adds). */
static int vl_structural_zero(int i, int j) {
  return (i >= NC && j < NC) || (i < NC && j < NC && i > j) || (i >= NC && j >= NC && j > i);
}

static double vl_entry(const double x[NV][NV], const double y[NV][NV], int i, int j) {
  double a = 0.0;
  if (i < NC && j < NC) { /* U U */
    for (int l = i; l <= j; ++l) a += x[i][l] * y[l][j];
  } else if (i >= NC && j >= NC) { /* L L */
    /* i, j < NV: the callers' loops (cppcheck cannot see them). */
    // cppcheck-suppress arrayIndexOutOfBoundsCond
    for (int l = j; l <= i; ++l) a += x[i][l] * y[l][j];
  } else if (i < NC) { /* U F + F L */
    for (int l = i; l < NC; ++l) a += x[i][l] * y[l][j];
    for (int l = j; l < NV; ++l) a += x[i][l] * y[l][j];
  }
  return a;
}

/* expm of the 10 x 10 Van Loan matrix: Taylor series to order ON_VAN_LOAN_ORDER after scaling
 * by 2^-s so that the norm is <= 0.5, then s squarings. */
static void expm10(on_clock_scratch* c) {
  double norm = 0.0;
  for (int i = 0; i < NV; ++i) {
    double row = 0.0;
    for (int j = 0; j < NV; ++j) row += fabs(c->m[i][j]);
    if (row > norm) norm = row;
  }
  int s = 0;
  double scale = 1.0;
  while (norm * scale > 0.5 && s < 40) {
    scale *= 0.5;
    ++s;
  }
  for (int i = 0; i < NV; ++i)
    for (int j = 0; j < NV; ++j) {
      c->m[i][j] *= scale;
      c->e[i][j] = (i == j) ? 1.0 : 0.0;
      c->t[i][j] = c->e[i][j];
    }
  double tmp[NV];
  for (int k = 1; k <= ON_VAN_LOAN_ORDER; ++k) { /* t <- t m / k; e += t */
    for (int i = 0; i < NV; ++i) {
      for (int j = 0; j < NV; ++j)
        tmp[j] = vl_structural_zero(i, j) ? 0.0 : vl_entry(c->t, c->m, i, j) / (double)k;
      for (int j = 0; j < NV; ++j) {
        c->t[i][j] = tmp[j];
        c->e[i][j] += tmp[j];
      }
    }
  }
  for (int q = 0; q < s; ++q) { /* e <- e e, row by row via t as scratch */
    for (int i = 0; i < NV; ++i)
      for (int j = 0; j < NV; ++j)
        c->t[i][j] = vl_structural_zero(i, j) ? 0.0 : vl_entry(c->e, c->e, i, j);
    for (int i = 0; i < NV; ++i)
      for (int j = 0; j < NV; ++j) c->e[i][j] = c->t[i][j];
  }
}

/* UD factorisation of a symmetric PSD 5 x 5 matrix q (in c->t[0..4][0..4]); writes G (unit
 * upper) and dq to the cache; drops columns with dq <= 0 (noise-free directions). */
static void factor_clock_q(on_clock_scratch* c, on_clock_cache* out) {
  double(*p)[NC] = c->p;
  double(*u)[NC] = c->u;
  for (int i = 0; i < NC; ++i)
    for (int j = 0; j < NC; ++j) {
      p[i][j] = 0.5 * (c->t[i][j] + c->t[j][i]);
      u[i][j] = 0.0;
    }
  double d[NC] = {0};
  for (int j = NC - 1; j >= 0; --j) {
    d[j] = p[j][j];
    u[j][j] = 1.0;
    const double inv = d[j] > 0.0 ? 1.0 / d[j] : 0.0;
    for (int i = 0; i < j; ++i) {
      u[i][j] = p[i][j] * inv;
      for (int k = 0; k <= i; ++k) p[k][i] -= u[k][j] * d[j] * u[i][j];
    }
  }
  out->nq = 0;
  for (int j = 0; j < NC; ++j) {
    if (!(d[j] > 0.0)) continue;
    for (int i = 0; i < NC; ++i) out->g[i][out->nq] = (on_real)u[i][j];
    out->dq[out->nq] = (on_real)d[j];
    out->nq++;
  }
}

/* Continuous clock model A of (b, d, x1f, x2f, w) (docs/design.md §4.2): b' = d + x1f (+ w),
 * the two-state flicker filter, and (modified filter) w' = -w / tau_w. */
void on_model_clock_continuous(const on_config* cfg, on_real a[NC][NC]) {
  for (int i = 0; i < NC; ++i)
    for (int j = 0; j < NC; ++j) a[i][j] = ON_R(0.0);
  int32_t idx[ON_DRIFT_TERMS_MAX];
  const int32_t nd = on_drift_terms(cfg->kind, -1, 0, idx);
  for (int32_t i = 0; i < nd; ++i) a[0][idx[i] - ON_S_B] = ON_R(1.0); /* b' = d + x1f (+ w) */
  a[2][2] = -cfg->flicker_b1;
  a[2][3] = cfg->flicker_b1;
  a[3][3] = -cfg->flicker_b2;
  if (cfg->kind == ON_FILTER_MODIFIED) a[4][4] = -ON_R(1.0) / cfg->warmup_tau;
}

/* Van Loan (Brown & Hwang 3.9): M = [[-A, Qc], [0, A']] dt; Phi = E22', Qd = Phi E12. Leaves
 * exp(M) in c->e and Qd in c->t[0..NC-1][0..NC-1]. */
static void clock_van_loan(const on_config* cfg, double dt, on_clock_scratch* c) {
  double(*a)[NC] = c->a;
  on_real a_model[NC][NC]; /* in the filter's precision (the output step's A, on_model_f_apply) */
  on_model_clock_continuous(cfg, a_model);
  for (int i = 0; i < NC; ++i)
    for (int j = 0; j < NC; ++j) a[i][j] = (double)a_model[i][j];
  const double qc[NC] = {(double)cfg->q_b, (double)cfg->q_d, (double)cfg->q_x1f, (double)cfg->q_x2f,
                         0.0};
  for (int i = 0; i < NV; ++i)
    for (int j = 0; j < NV; ++j) c->m[i][j] = 0.0;
  for (int i = 0; i < NC; ++i) {
    for (int j = 0; j < NC; ++j) {
      c->m[i][j] = -a[i][j] * dt;
      c->m[NC + i][NC + j] = a[j][i] * dt;
    }
    c->m[i][NC + i] = qc[i] * dt;
  }
  expm10(c);
  for (int i = 0; i < NC; ++i)
    for (int j = 0; j < NC; ++j) {
      double s = 0.0;
      for (int k = 0; k < NC; ++k) s += c->e[NC + k][NC + i] * c->e[k][NC + j];
      c->t[i][j] = s;
    }
}

on_status on_model_clock_step(const on_config* cfg, double dt, on_real phi[][ON_CLOCK_STATES],
                              on_real qd[][ON_CLOCK_STATES], on_clock_scratch* c) {
  if (!cfg || !phi || !qd || !c) return ON_ERR_NULL;
  if (!(dt > 0.0) || !isfinite(dt)) return ON_ERR_RANGE;
  clock_van_loan(cfg, dt, c);
  for (int i = 0; i < NC; ++i)
    for (int j = 0; j < NC; ++j) {
      phi[i][j] = (on_real)c->e[NC + j][NC + i];
      qd[i][j] = (on_real)(0.5 * (c->t[i][j] + c->t[j][i]));
    }
  return ON_OK;
}

void on_model_clock_block(const on_config* cfg, double dt, on_clock_cache* out,
                          on_clock_scratch* c) {
  clock_van_loan(cfg, dt, c);
  for (int i = 0; i < NC; ++i)
    for (int j = 0; j < NC; ++j) out->phi[i][j] = (on_real)c->e[NC + j][NC + i];
  factor_clock_q(c, out);
  /* baro Markov error over dt: sigma^2 (1 - exp(-2 dt / tau)) */
  const double sb = (double)cfg->baro_sigma;
  out->baro_dq = (on_real)(sb * sb * (1.0 - exp(-2.0 * dt / (double)cfg->baro_tau)));
  /* range biases: the same exact first-order Markov step (Brown & Hwang 4.2) */
  out->bias_phi = ON_R(1.0);
  out->bias_dq = ON_R(0.0);
  if (cfg->range_bias_slots > 0) {
    const double sr = (double)cfg->range_bias_sigma, e = exp(-dt / (double)cfg->range_bias_tau);
    out->bias_phi = (on_real)e;
    out->bias_dq = (on_real)(sr * sr * (1.0 - e * e));
  }
  out->iono_phi = ON_R(1.0);
  out->iono_dq = ON_R(0.0);
  if (on_config_iono_state(cfg) >= 0) {
    const double si = (double)cfg->iono_sigma, e = exp(-dt / (double)cfg->iono_tau);
    out->iono_phi = (on_real)e;
    out->iono_dq = (on_real)(si * si * (1.0 - e * e));
  }
  out->dt = dt;
}
