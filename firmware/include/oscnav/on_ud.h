/* UD-factorised covariance P = U D U' (U unit upper triangular, D diagonal), Bierman 1977:
 * Thornton's MWGS time update and Bierman's scalar measurement update. Matrices are dense
 * row-major [ON_MAX_STATES][...], only the leading n x n block is used. */
#ifndef OSCNAV_ON_UD_H
#define OSCNAV_ON_UD_H

#include "oscnav/on_types.h"

#define ON_MAX_WCOLS (ON_MAX_STATES + ON_MAX_QCOLS)

typedef struct {
  on_real u[ON_MAX_STATES][ON_MAX_STATES]; /* unit upper triangular factor */
  on_real d[ON_MAX_STATES]; /* diagonal factor (variances of the decorrelated states) */
} on_ud;

typedef struct {
  on_real w[ON_MAX_STATES][ON_MAX_WCOLS];      /* [Phi U | G] */
  on_real dw[ON_MAX_WCOLS];                    /* [D | Dq] */
  on_real u_new[ON_MAX_STATES][ON_MAX_STATES]; /* MWGS output (committed only on success) */
  on_real d_new[ON_MAX_STATES];
  on_real c[ON_MAX_WCOLS];
  int32_t nz[ON_MAX_WCOLS];
} on_ud_workspace;

/* U = I, D = diag(sigma^2). */
void on_ud_init_diag(on_ud* ud, int32_t n, const on_real* sigma);

/* P <- Phi P Phi' + G Dq G' (Thornton MWGS). g is n x nq row-major with row stride ON_MAX_QCOLS.
 * Returns ON_ERR_NUMERIC (and leaves ud unchanged) if a new D would be non-positive. */
on_status on_ud_time_update(on_ud* ud, int32_t n, const on_real phi[][ON_MAX_STATES],
                            const on_real g[][ON_MAX_QCOLS], const on_real* dq, int32_t nq,
                            on_ud_workspace* ws);

/* Innovation variance S = h P h' + r without changing anything. f_out, v_out: n-vectors used
 * by on_ud_scalar_update (f = U' h, v = D f). */
on_real on_ud_innovation_variance(const on_ud* ud, int32_t n, const on_real* h, on_real r,
                                  on_real* f_out, on_real* v_out);

/* Bierman scalar update with innovation nu (z - h x): updates x, U, D. f and v from
 * on_ud_innovation_variance; gain is an n-vector scratch. */
on_status on_ud_scalar_update(on_ud* ud, int32_t n, on_real* x, on_real nu, on_real r,
                              const on_real* f, const on_real* v, on_real* gain);

/* P_ii = sum_j U_ij^2 D_j. */
on_real on_ud_variance(const on_ud* ud, int32_t n, int32_t i);

#endif
