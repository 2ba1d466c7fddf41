/* <math.h> in the filter's precision (on_real): the float build's single-precision FPU does
 * sqrtf and fabsf in one instruction each and newlib's sinf/cosf/atan2f/asinf in float, where
 * a double call would run in software (soft-float) on a Cortex-M4F. The double build calls the
 * double functions, so its results do not change. */
#ifndef OSCNAV_ON_REAL_MATH_H
#define OSCNAV_ON_REAL_MATH_H

#include <math.h>
#include <stdint.h>

#include "oscnav/on_types.h"

#ifdef OSCNAV_USE_FLOAT
#define ON_LIBM(name) name##f /* the float function of <math.h>: sqrtf, sinf, ... */
#else
#define ON_LIBM(name) name
#endif
static inline on_real on_sqrt_r(on_real x) { return ON_LIBM(sqrt)(x); }
static inline on_real on_fabs_r(on_real x) { return ON_LIBM(fabs)(x); }
static inline on_real on_sin_r(on_real x) { return ON_LIBM(sin)(x); }
static inline on_real on_cos_r(on_real x) { return ON_LIBM(cos)(x); }
static inline on_real on_asin_r(on_real x) { return ON_LIBM(asin)(x); }
static inline on_real on_atan2_r(on_real y, on_real x) { return ON_LIBM(atan2)(y, x); }

/* sum += inc with the rounding error carried in comp (Kahan's compensated summation, Higham,
 * Accuracy and Stability of Numerical Algorithms, 4.3): the sum keeps about one rounding of its
 * own however many small increments it takes. In float the output state's 500 Euler steps
 * between two 10-s epochs would otherwise lose up to half an ulp each of a state of hundreds of
 * metres (the INS position error, the clock phase): centimetres after an hour. The double
 * build adds plainly (2e-16 of the state per step: nothing to compensate). */
static inline void on_add_compensated(on_real* sum, on_real* comp, on_real inc) {
#ifdef OSCNAV_USE_FLOAT
  const on_real y = inc - *comp;
  const on_real t = *sum + y;
  *comp = (t - *sum) - y;
  *sum = t;
#else
  (void)comp;
  *sum += inc;
#endif
}

/* The IEEE-754 bit pattern of a double (C11 6.5.2.3: a union member read reinterprets the
 * bytes). Finiteness, magnitude and cache-key tests on it are integer operations: the float
 * build's Cortex-M4F has no double-precision compare, so there each isfinite, fabs(x) < L or
 * x == y on doubles would be a soft-float call. */
static inline uint64_t on_double_bits(double x) {
  union {
    double d;
    uint64_t u;
  } b;
  b.d = x;
  return b.u;
}
#define ON_DOUBLE_EXP_BITS 0x7ff0000000000000ULL /* exponent all ones: Inf or NaN */
#define ON_DOUBLE_ABS_BITS 0x7fffffffffffffffULL /* everything but the sign */

/* 1 if x is finite (the exponent field is not all ones). */
static inline int on_finite_d(double x) {
  return (on_double_bits(x) & ON_DOUBLE_EXP_BITS) != ON_DOUBLE_EXP_BITS;
}

/* isfinite, isnan and isinf of an on_real by its bit pattern: in the float build a float is
 * tested as a float (the casts to double these replace were soft-float calls on a Cortex-M4F,
 * in every UD column and every update); the same answers as <math.h>'s. */
#ifdef OSCNAV_USE_FLOAT
static inline uint32_t on_real_bits(on_real x) {
  union {
    float f;
    uint32_t u;
  } b;
  b.f = x;
  return b.u;
}
static inline int on_finite_r(on_real x) { return (on_real_bits(x) & 0x7f800000u) != 0x7f800000u; }
static inline int on_isnan_r(on_real x) { return (on_real_bits(x) & 0x7fffffffu) > 0x7f800000u; }
static inline int on_isinf_r(on_real x) { return (on_real_bits(x) & 0x7fffffffu) == 0x7f800000u; }
#else
static inline int on_finite_r(on_real x) {
  return (on_double_bits(x) & ON_DOUBLE_EXP_BITS) != ON_DOUBLE_EXP_BITS;
}
static inline int on_isnan_r(on_real x) {
  return (on_double_bits(x) & ON_DOUBLE_ABS_BITS) > ON_DOUBLE_EXP_BITS;
}
static inline int on_isinf_r(on_real x) {
  return (on_double_bits(x) & ON_DOUBLE_ABS_BITS) == ON_DOUBLE_EXP_BITS;
}
#endif

/* |x| < limit, |x| <= limit for a finite limit > 0: the patterns of non-negative doubles order
 * like their values, and those of Inf and NaN lie above every finite one, so a non-finite x
 * fails (as fabs(x) < limit does). */
static inline int on_abs_below(double x, double limit) {
  return (on_double_bits(x) & ON_DOUBLE_ABS_BITS) < on_double_bits(limit);
}
static inline int on_abs_at_most(double x, double limit) {
  return (on_double_bits(x) & ON_DOUBLE_ABS_BITS) <= on_double_bits(limit);
}

/* 0 < x <= limit for a finite limit > 0 (x = +0 has the pattern 0, negative x, Inf and NaN lie
 * above every finite positive pattern in unsigned order). */
static inline int on_positive_at_most(double x, double limit) {
  return on_double_bits(x) - 1u < on_double_bits(limit);
}

#endif
