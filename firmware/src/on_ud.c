#include "oscnav/on_ud.h"

void on_ud_init_diag(on_ud* ud, int32_t n, const on_real* sigma) {
  for (int32_t i = 0; i < n; ++i) {
    for (int32_t j = 0; j < n; ++j) ud->u[i][j] = (i == j) ? ON_R(1.0) : ON_R(0.0);
    ud->d[i] = sigma[i] * sigma[i];
  }
}

on_status on_ud_time_update(on_ud* ud, int32_t n, const on_real phi[][ON_MAX_STATES],
                            const on_real g[][ON_MAX_QCOLS], const on_real* dq, int32_t nq,
                            on_ud_workspace* ws) {
  const int32_t m = n + nq;
  /* W = [Phi U | G]; Phi is sparse, so zero entries are skipped (U is upper triangular). */
  for (int32_t i = 0; i < n; ++i) {
    for (int32_t j = 0; j < n; ++j) ws->w[i][j] = ON_R(0.0);
    for (int32_t k = 0; k < n; ++k) {
      const on_real p = phi[i][k];
      if (p == ON_R(0.0)) continue;
      for (int32_t j = k; j < n; ++j) ws->w[i][j] += p * ud->u[k][j];
    }
    for (int32_t j = 0; j < nq; ++j) ws->w[i][n + j] = g[i][j];
  }
  for (int32_t j = 0; j < n; ++j) ws->dw[j] = ud->d[j];
  for (int32_t j = 0; j < nq; ++j) ws->dw[n + j] = dq[j];

  /* Modified weighted Gram-Schmidt, last row first (Bierman 1977, Thornton). */
  on_real* d_new = ws->d_new;
  on_real(*u_new)[ON_MAX_STATES] = ws->u_new;
  on_real* c = ws->c;
  int32_t* nz = ws->nz;
  for (int32_t j = n - 1; j >= 0; --j) {
    /* Row j's non-zero columns: the inner products and updates below only touch them (W is
     * sparse: Phi is sparse and G has a few entries per column). */
    int32_t nnz = 0;
    on_real dj = ON_R(0.0);
    for (int32_t k = 0; k < m; ++k) {
      const on_real wjk = ws->w[j][k];
      if (wjk == ON_R(0.0)) continue;
      c[k] = wjk * ws->dw[k];
      dj += wjk * c[k];
      nz[nnz++] = k;
    }
    if (!(dj > ON_R(0.0))) return ON_ERR_NUMERIC;
    d_new[j] = dj;
    const on_real inv = ON_R(1.0) / dj;
    for (int32_t i = 0; i < j; ++i) {
      on_real* wi = ws->w[i];
      on_real s = ON_R(0.0);
      for (int32_t q = 0; q < nnz; ++q) s += wi[nz[q]] * c[nz[q]];
      s *= inv;
      u_new[i][j] = s;
      if (s == ON_R(0.0)) continue;
      const on_real* wj = ws->w[j];
      for (int32_t q = 0; q < nnz; ++q) wi[nz[q]] -= s * wj[nz[q]];
    }
  }
  for (int32_t i = 0; i < n; ++i) {
    ud->d[i] = d_new[i];
    for (int32_t j = 0; j < n; ++j)
      ud->u[i][j] = (j > i) ? u_new[i][j] : (i == j ? ON_R(1.0) : ON_R(0.0));
  }
  return ON_OK;
}

on_real on_ud_innovation_variance(const on_ud* ud, int32_t n, const on_real* h, on_real r,
                                  on_real* f, on_real* v) {
  /* f = U' h over the (few) non-zero entries of h: PR and PRR rows have 4 to 6. */
  int32_t idx[ON_MAX_STATES];
  int32_t nh = 0;
  for (int32_t i = 0; i < n; ++i)
    if (h[i] != ON_R(0.0)) idx[nh++] = i;
  on_real s = r;
  for (int32_t j = 0; j < n; ++j) {
    on_real fj = h[j];
    for (int32_t q = 0; q < nh && idx[q] < j; ++q) fj += ud->u[idx[q]][j] * h[idx[q]];
    f[j] = fj;
    v[j] = ud->d[j] * fj;
    s += fj * v[j];
  }
  return s;
}

on_status on_ud_scalar_update(on_ud* ud, int32_t n, on_real* x, on_real nu, on_real r,
                              const on_real* f, const on_real* v, on_real* gain) {
  on_real alpha = r;
  for (int32_t j = 0; j < n; ++j) {
    const on_real alpha_prev = alpha;
    alpha += f[j] * v[j];
    if (!(alpha > ON_R(0.0)) || !(alpha_prev > ON_R(0.0))) return ON_ERR_NUMERIC;
    ud->d[j] *= alpha_prev / alpha;
    gain[j] = v[j];
    const on_real p = -f[j] / alpha_prev;
    for (int32_t i = 0; i < j; ++i) {
      const on_real u_old = ud->u[i][j];
      ud->u[i][j] = u_old + gain[i] * p;
      gain[i] += u_old * v[j];
    }
  }
  const on_real k = nu / alpha;
  for (int32_t i = 0; i < n; ++i) x[i] += gain[i] * k;
  return ON_OK;
}

on_real on_ud_variance(const on_ud* ud, int32_t n, int32_t i) {
  on_real p = ud->d[i];
  for (int32_t j = i + 1; j < n; ++j) p += ud->u[i][j] * ud->u[i][j] * ud->d[j];
  return p;
}
