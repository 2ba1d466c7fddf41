#include "oscnav/on_select.h"

#include <math.h>

double on_gdop(const double u[][3], const int32_t* idx, int32_t k) {
  double a[4][4] = {{0}};
  for (int32_t r = 0; r < k; ++r) {
    const double h[4] = {u[idx[r]][0], u[idx[r]][1], u[idx[r]][2], 1.0};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) a[i][j] += h[i] * h[j];
  }
  /* Cholesky of the 4 x 4 normal matrix, then trace of its inverse. */
  double l[4][4] = {{0}};
  for (int j = 0; j < 4; ++j) {
    double s = a[j][j];
    for (int k2 = 0; k2 < j; ++k2) s -= l[j][k2] * l[j][k2];
    if (!(s > 1e-12)) return -1.0;
    l[j][j] = sqrt(s);
    for (int i = j + 1; i < 4; ++i) {
      double t = a[i][j];
      for (int k2 = 0; k2 < j; ++k2) t -= l[i][k2] * l[j][k2];
      l[i][j] = t / l[j][j];
    }
  }
  double trace = 0.0;
  for (int c = 0; c < 4; ++c) { /* column c of L^-1, then |.|^2 summed = trace((LL')^-1) */
    double y[4] = {0};
    for (int i = 0; i < 4; ++i) {
      double t = (i == c) ? 1.0 : 0.0;
      for (int k2 = 0; k2 < i; ++k2) t -= l[i][k2] * y[k2];
      y[i] = t / l[i][i];
    }
    for (int i = 0; i < 4; ++i) trace += y[i] * y[i];
  }
  return sqrt(trace);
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
