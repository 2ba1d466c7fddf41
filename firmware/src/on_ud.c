#include "oscnav/on_ud.h"

#include <math.h>

void on_ud_init_diag(on_ud* ud, int32_t n, const on_real* sigma) {
  for (int32_t i = 0; i < n; ++i) {
    for (int32_t j = 0; j < n; ++j) ud->u[i][j] = (i == j) ? ON_R(1.0) : ON_R(0.0);
    ud->d[i] = sigma[i] * sigma[i];
  }
}

/* f[j] += sum over the rows r of U[r][j] h[r], for j after each row's own index: three rows
 * per sweep, so each f[j] is loaded and stored once per group. */
static void add_rows3(const on_ud* ud, int32_t n, const on_real* h, int32_t ra, int32_t rb,
                      int32_t rc, on_real* f) {
  const on_real* ua = ud->u[ra];
  const on_real* ub = ud->u[rb];
  const on_real* uc = ud->u[rc];
  const on_real ha = h[ra], hb = h[rb], hc = h[rc];
  int32_t j = ra + 1;
  for (; j <= rb; ++j) f[j] += ua[j] * ha;
  for (; j <= rc; ++j) {
    on_real t = f[j];
    t += ua[j] * ha;
    t += ub[j] * hb;
    f[j] = t;
  }
  for (; j < n; ++j) {
    on_real t = f[j];
    t += ua[j] * ha;
    t += ub[j] * hb;
    t += uc[j] * hc;
    f[j] = t;
  }
}

/* f = U' h for a sparse h, i.e. f_j = h_j + sum_{i<j} U_ij h_i, from the rows of U whose
 * h_i != 0 only. Used for the innovation variance (PR and PRR rows have 4 to 6 non-zeros) and
 * for the rows of Phi U (row i of Phi U is U' times row i of Phi; 7 to 13 non-zeros). */
static void ut_times(const on_ud* ud, int32_t n, const on_real* h, on_real* f) {
  int32_t nz[ON_MAX_STATES] = {0};
  int32_t m = 0;
  for (int32_t j = 0; j < n; ++j) {
    f[j] = h[j];
    if (h[j] != ON_R(0.0)) nz[m++] = j;
  }
  int32_t q = 0;
  for (; q + 3 <= m; q += 3) add_rows3(ud, n, h, nz[q], nz[q + 1], nz[q + 2], f);
  for (; q < m; ++q) {
    const on_real* ui = ud->u[nz[q]];
    const on_real hi = h[nz[q]];
    for (int32_t j = nz[q] + 1; j < n; ++j) f[j] += ui[j] * hi;
  }
}

/* Rows 0..nd-1 of A = Phi U (U unit upper triangular; zero Phi entries skipped). */
static void dynamic_rows(const on_ud* ud, int32_t n, int32_t nd, const on_real phi[][ON_MAX_STATES],
                         on_ud_workspace* ws) {
  for (int32_t i = 0; i < nd; ++i) ut_times(ud, n, phi[i], ws->rows.a[i]);
}

/* MWGS of A[0..nd-1][0..nd-1] with weights D[0..nd-1], last row first (Bierman 1977, VI.4):
 * A11 D A11' = V E V'. Only the first nd columns of A are modified. */
static on_status mwgs_dynamic(const on_ud* ud, int32_t nd, on_ud_workspace* ws) {
  on_real* c = ws->c;
  for (int32_t j = nd - 1; j >= 0; --j) {
    const on_real* aj = ws->rows.a[j];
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
      on_real* ai = ws->rows.a[i];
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

/* U D U' + sum_q c_q a_q a_q' for up to ON_UD_NOISE_GROUP columns (c_q >= 0): Agee-Turner
 * rank-one updates (Bierman 1977, V.3) fused into one bottom-up sweep over rows 0..m, m the
 * last non-zero entry of any a_q. Row i needs s_qj (a_q after row j) and the gain b_qj of the
 * rows j > i only, so each inner loop walks one contiguous row of U and applies the columns in
 * order q = 0, 1, ... to each element; the result equals the column-by-column updates. Unused
 * columns are zero (c = 0, a = 0: no-ops). s is overwritten; d stays > 0 as d + c s^2 >= d. */
static void rank_one_group(on_ud* ud, int32_t m, on_real* c, on_real s[][ON_MAX_STATES],
                           on_real b[][ON_MAX_STATES]) {
  for (int32_t i = m; i >= 0; --i) {
    on_real* ui = ud->u[i];
    on_real s0 = s[0][i], s1 = s[1][i], s2 = s[2][i], s3 = s[3][i];
    for (int32_t j = m; j > i; --j) {
      on_real u = ui[j];
      s0 -= s[0][j] * u;
      u += b[0][j] * s0;
      s1 -= s[1][j] * u;
      u += b[1][j] * s1;
      s2 -= s[2][j] * u;
      u += b[2][j] * s2;
      s3 -= s[3][j] * u;
      u += b[3][j] * s3;
      ui[j] = u;
    }
    const on_real si[ON_UD_NOISE_GROUP] = {s0, s1, s2, s3};
    on_real di = ud->d[i];
    for (int32_t q = 0; q < ON_UD_NOISE_GROUP; ++q) {
      const on_real a = si[q];
      s[q][i] = a;
      b[q][i] = ON_R(0.0);
      if (a == ON_R(0.0)) continue;
      const on_real dn = di + c[q] * a * a;
      const on_real inv = ON_R(1.0) / dn;
      b[q][i] = c[q] * a * inv;
      c[q] = c[q] * di * inv;
      di = dn;
    }
    ud->d[i] = di;
  }
}

/* G diag(dq) G' added in groups of up to ON_UD_NOISE_GROUP consecutive columns whose last rows
 * lie within 3 of the group's first (a group's sweep costs ~M^2/2 element updates for its
 * largest last row M, so columns far apart go to different groups). */
static void add_process_noise(on_ud* ud, const on_noise_col* noise, int32_t nq,
                              on_ud_workspace* ws) {
  int32_t q = 0;
  while (q < nq) {
    const int32_t m0 = noise[q].row + noise[q].len - 1;
    int32_t m = m0;
    int32_t k = 1;
    for (; k < ON_UD_NOISE_GROUP && q + k < nq; ++k) {
      const int32_t mk = noise[q + k].row + noise[q + k].len - 1;
      if (mk > m0 + 3 || mk < m0 - 3) break;
      if (mk > m) m = mk;
    }
    on_real c[ON_UD_NOISE_GROUP];
    for (int32_t t = 0; t < ON_UD_NOISE_GROUP; ++t) {
      on_real* st = ws->rows.noise.s[t];
      for (int32_t i = 0; i <= m; ++i) st[i] = ON_R(0.0);
      c[t] = ON_R(0.0);
      if (t >= k) continue;
      const on_noise_col* col = &noise[q + t];
      c[t] = col->dq;
      for (int32_t i = 0; i < col->len; ++i) st[col->row + i] = col->g[i];
    }
    rank_one_group(ud, m, c, ws->rows.noise.s, ws->rows.noise.b);
    q += k;
  }
}

on_status on_ud_time_update(on_ud* ud, int32_t n, int32_t nd, const on_real phi[][ON_MAX_STATES],
                            const on_noise_col* noise, int32_t nq, on_ud_workspace* ws) {
  if (nd < 1 || nd > ON_MAX_DYN || nd > n || n > ON_MAX_STATES || nq < 0 || nq > ON_MAX_QCOLS)
    return ON_ERR_CONFIG;
  ws->num_scaled = 0;
  for (int32_t j = nd; j < n; ++j) {
    const on_real s = phi[j][j];
    if (!(s > ON_R(0.0)) || !isfinite((double)s)) return ON_ERR_NUMERIC;
    ws->inv_s[j] = ON_R(1.0) / s;
    if (s != ON_R(1.0)) ws->scaled[ws->num_scaled++] = j;
  }
  for (int32_t q = 0; q < nq; ++q) {
    const on_noise_col* col = &noise[q];
    if (col->row < 0 || col->len < 1 || col->len > ON_NOISE_LEN || col->row + col->len > n)
      return ON_ERR_CONFIG;
    if (!(col->dq >= ON_R(0.0)) || !isfinite((double)col->dq)) return ON_ERR_NUMERIC;
    for (int32_t i = 0; i < col->len; ++i)
      if (!isfinite((double)col->g[i])) return ON_ERR_NUMERIC;
  }

  /* Everything that can fail runs on the workspace first; ud is written only after. */
  dynamic_rows(ud, n, nd, phi, ws);
  const on_status st = mwgs_dynamic(ud, nd, ws);
  if (st != ON_OK) return st;

  bias_block(ud, n, nd, phi, ws);
  for (int32_t i = 0; i < nd; ++i) {
    on_real* ui = ud->u[i];
    for (int32_t j = i + 1; j < nd; ++j) ui[j] = ws->v[i][j];
    for (int32_t j = nd; j < n; ++j) ui[j] = ws->rows.a[i][j];
    for (int32_t q = 0; q < ws->num_scaled; ++q) ui[ws->scaled[q]] *= ws->inv_s[ws->scaled[q]];
    ud->d[i] = ws->e[i];
  }

  add_process_noise(ud, noise, nq, ws);
  return ON_OK;
}

on_real on_ud_innovation_variance(const on_ud* ud, int32_t n, const on_real* h, on_real r,
                                  on_real* f, on_real* v) {
  ut_times(ud, n, h, f);
  on_real s = r;
  for (int32_t j = 0; j < n; ++j) {
    v[j] = ud->d[j] * f[j];
    s += f[j] * v[j];
  }
  return s;
}

/* One element of the Bierman pass 2: U_ij <- U_ij + b lambda_j, b <- b + U_ij(old) v_j. */
static inline void bierman_element(on_real* uij, on_real* b, on_real lambda_j, on_real v_j) {
  const on_real u_old = *uij;
  *uij = u_old + *b * lambda_j;
  *b += u_old * v_j;
}

/* Rows i..i+3 of the Bierman pass 2: the triangle i < j < i+4 first, then the shared columns. */
static void bierman_rows4(on_ud* ud, int32_t n, int32_t i, const on_real* v, on_real* gain,
                          on_real* x, on_real k) {
  on_real* r0 = ud->u[i];
  on_real* r1 = ud->u[i + 1];
  on_real* r2 = ud->u[i + 2];
  on_real* r3 = ud->u[i + 3];
  on_real b0 = v[i], b1 = v[i + 1], b2 = v[i + 2], b3 = v[i + 3];
  bierman_element(&r0[i + 1], &b0, gain[i + 1], v[i + 1]);
  bierman_element(&r0[i + 2], &b0, gain[i + 2], v[i + 2]);
  bierman_element(&r1[i + 2], &b1, gain[i + 2], v[i + 2]);
  bierman_element(&r0[i + 3], &b0, gain[i + 3], v[i + 3]);
  bierman_element(&r1[i + 3], &b1, gain[i + 3], v[i + 3]);
  bierman_element(&r2[i + 3], &b2, gain[i + 3], v[i + 3]);
  for (int32_t j = i + 4; j < n; ++j) {
    const on_real lj = gain[j], vj = v[j];
    bierman_element(&r0[j], &b0, lj, vj);
    bierman_element(&r1[j], &b1, lj, vj);
    bierman_element(&r2[j], &b2, lj, vj);
    bierman_element(&r3[j], &b3, lj, vj);
  }
  gain[i] = b0;
  gain[i + 1] = b1;
  gain[i + 2] = b2;
  gain[i + 3] = b3;
  x[i] += b0 * k;
  x[i + 1] += b1 * k;
  x[i + 2] += b2 * k;
  x[i + 3] += b3 * k;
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
   * overwritten with the final b_i = (U v)_i. Rows go in blocks of 4 that share the loads of
   * lambda_j and v_j (the cost of this loop is the whole update). */
  const on_real k = nu * inv_prev;
  int32_t i = 0;
  for (; i + 4 <= n; i += 4) bierman_rows4(ud, n, i, v, gain, x, k);
  for (; i < n; ++i) {
    on_real* ui = ud->u[i];
    on_real b = v[i];
    for (int32_t j = i + 1; j < n; ++j) bierman_element(&ui[j], &b, gain[j], v[j]);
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
