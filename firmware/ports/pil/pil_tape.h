/* Processor-in-the-loop tape: fixed-size records, identical layout on the host (x86-64) and
 * the Cortex-M7 (AAPCS: 8-byte aligned doubles and int64). Inputs are written by the host from
 * a truth-simulator log; outputs are written by whichever build ran the filter. */
#ifndef OSCNAV_PIL_TAPE_H
#define OSCNAV_PIL_TAPE_H

#include "oscnav/on_filter.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { PIL_CONFIG = 1, PIL_EPHEMERIS = 2, PIL_INS = 3, PIL_EPOCH = 4, PIL_END = 5 };

typedef struct {
  int32_t kind; /* PIL_* */
  int32_t pad;
  union {
    on_config config;
    on_ephemeris ephemeris;
    on_ins_sample ins;
    on_gnss_epoch epoch;
  } u;
} pil_record;

/* One output per GNSS epoch (after the update). */
typedef struct {
  int64_t utime;  /* [us] */
  int32_t status; /* on_status of on_gnss_epoch_in */
  int32_t num_states;
  double state[ON_MAX_STATES]; /* estimate (filter units) */
  double sigma[ON_MAX_STATES]; /* 1-sigma */
  double lat, lon, h;          /* corrected position */
  double nis;
  double min_d;     /* smallest UD diagonal (> 0 = covariance positive definite) */
  int32_t accepted; /* accepted scalar measurements */
  int32_t pad;
  uint32_t cycles;     /* SysTick-derived instruction count of the epoch call (M7 only) */
  uint32_t ins_cycles; /* instruction count of the last INS sample call (M7 only) */
} pil_output;

#ifdef __cplusplus
}
#endif

#endif
