/* Adaptive frequency noise (the paper's closing suggestion): a two-sided CUSUM (Page 1954;
 * Basseville & Nikiforov 1993, 2.2) on the normalised common-mode pre-fit range-rate
 * innovation of each epoch,
 *   z_k = nu_k / sqrt(S_k),  nu_k = mean_i (z_prr,i - h_prr,i x),  S_k = hbar P hbar' + r^2 / m,
 * hbar = mean_i h_prr,i over the m range rates of the used set. A receiver clock frequency
 * error the filter does not expect (a shock's step, excess noise under vibration) moves every
 * satellite's range rate alike, so it moves nu_k by the whole error while white range-rate
 * noise averages down; z_k is N(0, 1) and white while the filter's model holds.
 *   g+_k = max(0, g+_(k-1) + z_k - kappa),  g-_k = max(0, g-_(k-1) - z_k - kappa),
 * alarm when max(g+, g-) > h; both sums restart after an alarm. kappa is half the shift (in
 * sigma of z) the detector is tuned for, h trades detection delay against false alarms
 * (docs/firmware.md "Adaptive frequency noise" has the measured curve). */
#ifndef OSCNAV_ON_ADAPTIVE_H
#define OSCNAV_ON_ADAPTIVE_H

#include "oscnav/on_types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
  on_real g_pos; /* [-] upper cumulative sum (z units) */
  on_real g_neg; /* [-] lower cumulative sum */
} on_cusum;

void on_cusum_init(on_cusum* c);

/* One epoch's statistic z (finite) with drift kappa >= 0 and threshold h > 0: returns 1 and
 * restarts both sums on an alarm, else 0. A non-finite z is ignored (returns 0, sums kept). */
int32_t on_cusum_step(on_cusum* c, on_real z, on_real kappa, on_real h);

/* The larger of the two sums (the statistic compared with h). */
on_real on_cusum_value(const on_cusum* c);

#ifdef __cplusplus
}
#endif

#endif
