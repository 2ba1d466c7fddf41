/* Satellite selection: the subset of k satellites with the smallest GDOP (exhaustive over
 * combinations, bounded by C(12, 6) = 924 subsets). */
#ifndef OSCNAV_ON_SELECT_H
#define OSCNAV_ON_SELECT_H

#include "oscnav/on_types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* [-] smallest Cholesky pivot of H'H a GDOP accepts (below: singular geometry). The float
 * build rounds an exactly singular H'H (entries up to k <= 12) to a pivot of up to ~1e-6, so it
 * needs 1e-5, where the GDOP is already beyond ~300. */
#ifdef OSCNAV_USE_FLOAT
#define ON_GDOP_PIVOT_MIN 1e-5
#else
#define ON_GDOP_PIVOT_MIN 1e-12
#endif

/* u: m unit line-of-sight vectors (user to SV, any frame), m <= ON_MAX_CHANNELS, in the filter's
 * precision (on_real: a GDOP needs no more, and the float build's single-precision FPU does it
 * in hardware). Writes the chosen indices to sel[0..k-1] (ascending) and the GDOP. If m <= k,
 * all are used. */
on_status on_select_best_gdop(const on_real u[][3], int32_t m, int32_t k, int32_t* sel,
                              int32_t* num_sel, double* gdop);

/* The same with a hint for k = 4: hint[0..3], four ascending indices into u (or 0 for none; an
 * unusable hint is ignored), a subset likely among the best (the previous epoch's four), whose
 * GDOP starts the search's screens so that few subsets are evaluated in full. The answer does
 * not depend on the hint: the same subset and GDOP bit for bit as without one. */
on_status on_select_best_gdop_hinted(const on_real u[][3], int32_t m, int32_t k,
                                     const int32_t* hint, int32_t* sel, int32_t* num_sel,
                                     double* gdop);

/* GDOP of a set (sqrt(trace((H'H)^-1)), H rows [u, 1]); returns < 0 if singular (a Cholesky
 * pivot below ON_GDOP_PIVOT_MIN). */
double on_gdop(const on_real u[][3], const int32_t* idx, int32_t k);

#ifdef __cplusplus
}
#endif

#endif
