#include "oscnav/on_select.h"

#include <math.h>

/* The normal matrix H'H of rows h = [u, 1], packed upper triangle
 * (a00 a01 a02 a03 a11 a12 a13 a22 a23 a33): a += h h'. */
static void normal_add(double a[10], const double u[3]) {
  a[0] += u[0] * u[0];
  a[1] += u[0] * u[1];
  a[2] += u[0] * u[2];
  a[3] += u[0];
  a[4] += u[1] * u[1];
  a[5] += u[1] * u[2];
  a[6] += u[1];
  a[7] += u[2] * u[2];
  a[8] += u[2];
  a[9] += 1.0;
}

/* sqrt(trace(A^-1)) for the packed 4 x 4 normal matrix: A = L L' (Cholesky, written out),
 * M = L^-1 by forward substitution, and trace(A^-1) = trace(M' M) = sum of M_ij^2.
 * Returns -1 if a pivot is <= 1e-12 (singular geometry). */
static double gdop_of_normal(const double a[10]) {
  const double eps = 1e-12;
  if (!(a[0] > eps)) return -1.0;
  const double l00 = sqrt(a[0]);
  const double l10 = a[1] / l00, l20 = a[2] / l00, l30 = a[3] / l00;
  const double p1 = a[4] - l10 * l10;
  if (!(p1 > eps)) return -1.0;
  const double l11 = sqrt(p1);
  const double l21 = (a[5] - l20 * l10) / l11, l31 = (a[6] - l30 * l10) / l11;
  const double p2 = a[7] - l20 * l20 - l21 * l21;
  if (!(p2 > eps)) return -1.0;
  const double l22 = sqrt(p2);
  const double l32 = (a[8] - l30 * l20 - l31 * l21) / l22;
  const double p3 = a[9] - l30 * l30 - l31 * l31 - l32 * l32;
  if (!(p3 > eps)) return -1.0;
  const double l33 = sqrt(p3);
  const double m00 = 1.0 / l00, m11 = 1.0 / l11, m22 = 1.0 / l22, m33 = 1.0 / l33;
  const double m10 = -l10 * m00 * m11;
  const double m21 = -l21 * m11 * m22;
  const double m20 = -(l20 * m00 + l21 * m10) * m22;
  const double m32 = -l32 * m22 * m33;
  const double m31 = -(l31 * m11 + l32 * m21) * m33;
  const double m30 = -(l30 * m00 + l31 * m10 + l32 * m20) * m33;
  return sqrt(m00 * m00 + m11 * m11 + m22 * m22 + m33 * m33 + m10 * m10 + m21 * m21 + m20 * m20 +
              m32 * m32 + m31 * m31 + m30 * m30);
}

double on_gdop(const double u[][3], const int32_t* idx, int32_t k) {
  double a[10] = {0};
  for (int32_t r = 0; r < k; ++r) normal_add(a, u[idx[r]]);
  return gdop_of_normal(a);
}

on_status on_select_best_gdop(const double u[][3], int32_t m, int32_t k, int32_t* sel,
                              int32_t* num_sel, double* gdop) {
  if (!u || !sel || !num_sel || !gdop) return ON_ERR_NULL;
  if (m < 4 || m > ON_MAX_CHANNELS || k < 4 || k > ON_MAX_CHANNELS) return ON_ERR_TOO_FEW_SV;
  if (m <= k) {
    for (int32_t i = 0; i < m; ++i) sel[i] = i;
    *num_sel = m;
    *gdop = on_gdop(u, sel, m);
    return *gdop > 0.0 ? ON_OK : ON_ERR_NUMERIC;
  }
  int32_t idx[ON_MAX_CHANNELS];
  for (int32_t i = 0; i < k; ++i) idx[i] = i;
  double best = -1.0;
  /* Lexicographic combinations; at most C(12, 6) = 924 iterations. */
  for (int32_t iter = 0; iter < 1000; ++iter) {
    const double g = on_gdop(u, idx, k);
    if (g > 0.0 && (best < 0.0 || g < best)) {
      best = g;
      for (int32_t i = 0; i < k; ++i) sel[i] = idx[i];
    }
    int32_t i = k - 1;
    while (i >= 0 && idx[i] == m - k + i) --i;
    if (i < 0) break;
    idx[i]++;
    for (int32_t j = i + 1; j < k; ++j) idx[j] = idx[j - 1] + 1;
  }
  if (best < 0.0) return ON_ERR_NUMERIC;
  *num_sel = k;
  *gdop = best;
  return ON_OK;
}
