#include "oscnav/on_ud.h"

#include <math.h>

void on_ud_init_diag(on_ud* ud, int32_t n, const on_real* sigma) {
  for (int32_t i = 0; i < n; ++i) {
    for (int32_t j = 0; j < n; ++j) ud->u[i][j] = (i == j) ? ON_R(1.0) : ON_R(0.0);
    ud->d[i] = sigma[i] * sigma[i];
  }
}

/* Rows 0..nd-1 of A = Phi U (U unit upper triangular; zero Phi entries skipped). */
static void dynamic_rows(const on_ud* ud, int32_t n, int32_t nd, const on_real phi[][ON_MAX_STATES],
                         on_ud_workspace* ws) {
  for (int32_t i = 0; i < nd; ++i) {
    on_real* ai = ws->a[i];
    for (int32_t j = 0; j < n; ++j) ai[j] = ON_R(0.0);
    for (int32_t k = 0; k < n; ++k) {
      const on_real p = phi[i][k];
      if (p == ON_R(0.0)) continue;
      const on_real* uk = ud->u[k];
      ai[k] += p;
      for (int32_t j = k + 1; j < n; ++j) ai[j] += p * uk[j];
    }
  }
}

/* MWGS of A[0..nd-1][0..nd-1] with weights D[0..nd-1], last row first (Bierman 1977, VI.4):
 * A11 D A11' = V E V'. Only the first nd columns of A are modified. */
static on_status mwgs_dynamic(const on_ud* ud, int32_t nd, on_ud_workspace* ws) {
  on_real* c = ws->c;
  for (int32_t j = nd - 1; j >= 0; --j) {
    const on_real* aj = ws->a[j];
    on_real ej = ON_R(0.0);
    for (int32_t k = 0; k < nd; ++k) {
      c[k] = aj[k] * ud->d[k];
      ej += aj[k] * c[k];
    }
    if (!(ej > ON_R(0.0)) || !isfinite((double)ej)) return ON_ERR_NUMERIC;
    ws->e[j] = ej;
    const on_real inv = ON_R(1.0) / ej;
    ws->v[j][j] = ON_R(1.0);
    for (int32_t i = 0; i < j; ++i) {
      on_real* ai = ws->a[i];
      on_real s = ON_R(0.0);
      for (int32_t k = 0; k < nd; ++k) s += ai[k] * c[k];
      s *= inv;
      ws->v[i][j] = s;
      for (int32_t k = 0; k < nd; ++k) ai[k] -= s * aj[k];
    }
  }
  return ON_OK;
}

/* Bias block in place: U_p' = Phi_p U_p S^-1, D_p' = S^2 D_p. Row i reads rows k > i, so rows
 * go top-down and each reads only rows not yet rewritten. Most bias rows are pure random
 * walks or constants (Phi_ii = 1, no coupling): those rows are only rescaled in the columns
 * whose S_j != 1 (the list in ws->scaled). */
static void bias_block(on_ud* ud, int32_t n, int32_t nd, const on_real phi[][ON_MAX_STATES],
                       const on_ud_workspace* ws) {
  for (int32_t i = nd; i < n; ++i) {
    on_real* ui = ud->u[i];
    const on_real pii = phi[i][i];
    int32_t coupled = 0;
    for (int32_t k = i + 1; k < n; ++k) coupled |= (phi[i][k] != ON_R(0.0));
    if (coupled || pii != ON_R(1.0)) {
      for (int32_t j = i + 1; j < n; ++j) ui[j] *= pii;
      for (int32_t k = i + 1; coupled && k < n; ++k) {
        const on_real p = phi[i][k];
        if (p == ON_R(0.0)) continue;
        const on_real* uk = ud->u[k];
        ui[k] += p;
        for (int32_t j = k + 1; j < n; ++j) ui[j] += p * uk[j];
      }
    }
    for (int32_t q = 0; q < ws->num_scaled; ++q) {
      const int32_t j = ws->scaled[q];
      if (j > i) ui[j] *= ws->inv_s[j];
    }
    ud->d[i] *= pii * pii;
  }
}

/* U D U' + c a a' (c >= 0), Agee-Turner, from the last non-zero entry m of a downwards
 * (Bierman 1977, V.3). Row-oriented: row i needs s_j = a_j and the gain b_j of the rows j > i
 * only, so rows run bottom-up and each inner loop walks one contiguous row of U. a is
 * overwritten with s, b is scratch. d stays > 0 because d_j + c s_j^2 >= d_j. */
static void rank_one(on_ud* ud, int32_t m, on_real c, on_real* a, on_real* b) {
  for (int32_t i = m; i >= 0; --i) {
    on_real ai = a[i];
    on_real* ui = ud->u[i];
    for (int32_t j = m; j > i; --j) {
      ai -= a[j] * ui[j];
      ui[j] += b[j] * ai;
    }
    a[i] = ai;
    if (ai == ON_R(0.0)) {
      b[i] = ON_R(0.0);
      continue;
    }
    const on_real di = ud->d[i];
    const on_real dn = di + c * ai * ai;
    const on_real inv = ON_R(1.0) / dn;
    b[i] = c * ai * inv;
    c = c * di * inv;
    ud->d[i] = dn;
  }
}

on_status on_ud_time_update(on_ud* ud, int32_t n, int32_t nd, const on_real phi[][ON_MAX_STATES],
                            const on_real g[][ON_MAX_QCOLS], const on_real* dq, int32_t nq,
                            on_ud_workspace* ws) {
  if (nd < 1 || nd > ON_MAX_DYN || nd > n || n > ON_MAX_STATES || nq < 0 || nq > ON_MAX_QCOLS)
    return ON_ERR_CONFIG;
  ws->num_scaled = 0;
  for (int32_t j = nd; j < n; ++j) {
    const on_real s = phi[j][j];
    if (!(s > ON_R(0.0)) || !isfinite((double)s)) return ON_ERR_NUMERIC;
    ws->inv_s[j] = ON_R(1.0) / s;
    if (s != ON_R(1.0)) ws->scaled[ws->num_scaled++] = j;
  }
  for (int32_t q = 0; q < nq; ++q)
    if (!(dq[q] >= ON_R(0.0)) || !isfinite((double)dq[q])) return ON_ERR_NUMERIC;

  /* Everything that can fail runs on the workspace first; ud is written only after. */
  dynamic_rows(ud, n, nd, phi, ws);
  const on_status st = mwgs_dynamic(ud, nd, ws);
  if (st != ON_OK) return st;

  bias_block(ud, n, nd, phi, ws);
  for (int32_t i = 0; i < nd; ++i) {
    on_real* ui = ud->u[i];
    for (int32_t j = i + 1; j < nd; ++j) ui[j] = ws->v[i][j];
    for (int32_t j = nd; j < n; ++j) ui[j] = ws->a[i][j];
    for (int32_t q = 0; q < ws->num_scaled; ++q) ui[ws->scaled[q]] *= ws->inv_s[ws->scaled[q]];
    ud->d[i] = ws->e[i];
  }

  for (int32_t q = 0; q < nq; ++q) {
    int32_t m = -1;
    for (int32_t i = 0; i < n; ++i) {
      ws->col[i] = g[i][q];
      if (g[i][q] != ON_R(0.0)) m = i;
    }
    if (m >= 0) rank_one(ud, m, dq[q], ws->col, ws->b);
  }
  return ON_OK;
}

on_real on_ud_innovation_variance(const on_ud* ud, int32_t n, const on_real* h, on_real r,
                                  on_real* f, on_real* v) {
  /* f = U' h: one row axpy per non-zero entry of h (PR and PRR rows have 4 to 6). */
  for (int32_t j = 0; j < n; ++j) f[j] = h[j];
  for (int32_t i = 0; i < n; ++i) {
    const on_real hi = h[i];
    if (hi == ON_R(0.0)) continue;
    const on_real* ui = ud->u[i];
    for (int32_t j = i + 1; j < n; ++j) f[j] += ui[j] * hi;
  }
  on_real s = r;
  for (int32_t j = 0; j < n; ++j) {
    v[j] = ud->d[j] * f[j];
    s += f[j] * v[j];
  }
  return s;
}

on_status on_ud_scalar_update(on_ud* ud, int32_t n, on_real* x, on_real nu, on_real r,
                              const on_real* f, const on_real* v, on_real* gain) {
  if (!(r > ON_R(0.0))) return ON_ERR_NUMERIC;
  /* Pass 1 (Bierman 1977, V.3): alpha_j = alpha_{j-1} + f_j v_j, d_j <- d_j alpha_{j-1} /
   * alpha_j, lambda_j = -f_j / alpha_{j-1}. alpha stays >= r > 0. lambda is kept in gain[]. */
  on_real alpha = r;
  on_real inv_prev = ON_R(1.0) / r;
  for (int32_t j = 0; j < n; ++j) {
    const on_real alpha_prev = alpha;
    alpha += f[j] * v[j];
    const on_real inv = ON_R(1.0) / alpha;
    ud->d[j] *= alpha_prev * inv;
    gain[j] = -f[j] * inv_prev;
    inv_prev = inv;
  }
  /* Pass 2, row by row: b = v_i + sum_{i<k<j} U_ik v_k (old U) is the gain accumulated up to
   * column j; U_ij <- U_ij + b lambda_j. Row i reads lambda_j (j > i) before gain[i] is
   * overwritten with the final b_i = (U v)_i. */
  const on_real k = nu * inv_prev;
  for (int32_t i = 0; i < n; ++i) {
    on_real* ui = ud->u[i];
    on_real b = v[i];
    for (int32_t j = i + 1; j < n; ++j) {
      const on_real u_old = ui[j];
      ui[j] = u_old + b * gain[j];
      b += u_old * v[j];
    }
    gain[i] = b;
    x[i] += b * k;
  }
  return ON_OK;
}

on_real on_ud_variance(const on_ud* ud, int32_t n, int32_t i) {
  on_real p = ud->d[i];
  for (int32_t j = i + 1; j < n; ++j) p += ud->u[i][j] * ud->u[i][j] * ud->d[j];
  return p;
}
