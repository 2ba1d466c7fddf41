/* oscnav firmware core: basic types, sizes and status codes.
 * The core is C11, allocation-free, has no global mutable state and uses only <math.h>. */
#ifndef OSCNAV_ON_TYPES_H
#define OSCNAV_ON_TYPES_H

#include <stdint.h>

#ifdef OSCNAV_USE_FLOAT
typedef float on_real; /* filter arithmetic precision (float build option) */
#define ON_R(x) ((on_real)(x##f))
#else
typedef double on_real; /* filter arithmetic precision (default) */
#define ON_R(x) ((on_real)(x))
#endif

#define ON_MAX_STATES 21   /* [-] paper filter 20, modified filter 21 */
#define ON_MAX_CHANNELS 12 /* [-] receiver channels */
#define ON_MAX_SV 32       /* [-] GPS PRNs 1..32 */
#define ON_MAX_QCOLS 12    /* [-] columns of the process-noise factor G: 3 + 3 + 1 + 5 */
#define ON_MAX_DYN 9       /* [-] dynamic block of the UD time update: position, velocity, psi */

/* Status codes: every API function returns one. Negative = input rejected, state untouched. */
typedef enum {
  ON_OK = 0,
  ON_ERR_NULL = -1,           /* a pointer argument was NULL */
  ON_ERR_NOT_INIT = -2,       /* filter not initialised, or no INS sample yet */
  ON_ERR_CONFIG = -3,         /* configuration invalid */
  ON_ERR_NONFINITE = -4,      /* NaN or Inf in an input */
  ON_ERR_RANGE = -5,          /* an input value out of its physical range */
  ON_ERR_TIME_BACKWARDS = -6, /* time tag earlier than the last accepted one */
  ON_ERR_TIME_GAP = -7,       /* gap since the last accepted input too long */
  ON_ERR_DUPLICATE_PRN = -8,  /* the same PRN twice in one epoch */
  ON_ERR_NO_EPHEMERIS = -9,   /* measurement for a satellite without ephemeris */
  ON_ERR_UNHEALTHY = -10,     /* satellite flagged unhealthy */
  ON_ERR_BAD_EPHEMERIS = -11, /* malformed ephemeris */
  ON_ERR_TOO_FEW_SV = -12,    /* fewer usable satellites than needed */
  ON_ERR_NUMERIC = -13,       /* a numerical failure was detected and the update refused */
  ON_ERR_BUFFER = -14         /* output buffer too small */
} on_status;

/* Reasons counted in the diagnostics (index into on_diagnostics.rejected[]). */
typedef enum {
  ON_REJ_NONFINITE = 0,
  ON_REJ_RANGE,
  ON_REJ_TIME_BACKWARDS,
  ON_REJ_TIME_GAP,
  ON_REJ_DUPLICATE_PRN,
  ON_REJ_NO_EPHEMERIS,
  ON_REJ_UNHEALTHY,
  ON_REJ_BAD_EPHEMERIS,
  ON_REJ_GATE_PR,  /* pseudo-range innovation failed the chi-square gate */
  ON_REJ_GATE_PRR, /* pseudo-range-rate innovation failed the gate */
  ON_REJ_NUMERIC,
  ON_REJ_COUNT
} on_reject_reason;

#endif
