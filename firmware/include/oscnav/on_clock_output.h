/* The clock block's output covariance between GNSS epochs.
 *
 * The filter's covariance (on_ud) lives at the last epoch, while the navigation output follows
 * every INS sample (x_out). The clock rows of F depend on the clock states only (b' = d + x1f
 * (+ w) + w_b, the flicker pair, the warm-up decay: on_model.h), so the marginal covariance
 * P_c of (b, d, x1f, x2f, w) propagates exactly on its own,
 *   P_c(t + dt) = Phi_c(dt) P_c(t) Phi_c(dt)' + Qd_c(dt)      (Brown & Hwang eq. 4.2.4),
 * with the same Van Loan Phi_c, Qd_c as the filter's time update. The output sigma of the clock
 * phase and frequency then grows between epochs as the model says it does, instead of staying
 * the last update's (a 5 x 5 block: 200 B of state, ~300 multiply-adds per INS sample).
 * The navigation states' sigma between epochs would need the full n x n propagation and is not
 * done (docs/firmware.md "Output sigma between epochs"). */
#ifndef OSCNAV_ON_CLOCK_OUTPUT_H
#define OSCNAV_ON_CLOCK_OUTPUT_H

#include "oscnav/on_config.h"
#include "oscnav/on_model.h"
#include "oscnav/on_types.h"
#include "oscnav/on_ud.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ON_CLOCK_STEP_RTOL 1e-3   /* [-] a cached step serves intervals within 0.1 % of its dt */
#define ON_CLOCK_STEP_MAX_S 12.0  /* [s] longest step (the filter's ON_PROP_STEP_MAX_S) */
#define ON_CLOCK_SUBSTEPS_MAX 300 /* [-] 3600 s (the max_coast_s bound) / ON_CLOCK_STEP_MAX_S */

typedef struct {
  on_real p[ON_CLOCK_STATES][ON_CLOCK_STATES];   /* [m^2, m^2/s, m^2/s^2] P_c of (b [m], d, x1f,
                                                    x2f, w [m/s]) at the output time */
  on_real step_dt;                               /* [s] interval phi, qd hold; <= 0 = none */
  on_real phi[ON_CLOCK_STATES][ON_CLOCK_STATES]; /* [-, s] Phi_c(step_dt) */
  on_real qd[ON_CLOCK_STATES][ON_CLOCK_STATES];  /* [m^2, m^2/s, m^2/s^2] Qd_c(step_dt) */
} on_clock_output;

/* P_c from the filter's factor P = U D U' (n states, the clock block at ON_S_B.. up to the
 * nb paper states; a missing warm-up state has a zero row and column). */
void on_clock_output_from_ud(on_clock_output* o, const on_ud* ud, int32_t n, int32_t nb);

/* P_c across dt [s] (> 0, finite, <= 3600 s: ON_ERR_RANGE otherwise) in equal sub-steps of at
 * most ON_CLOCK_STEP_MAX_S; the step's Phi_c, Qd_c are cached and reused while it stays within
 * ON_CLOCK_STEP_RTOL (the INS rate). scratch c is clobbered. */
on_status on_clock_output_propagate(on_clock_output* o, const on_config* cfg, on_real dt,
                                    on_clock_scratch* c);

/* Variance [m^2/s^2] of the total clock drift d + x1f (+ w, modified filter): h P_c h', plus,
 * when the receiver has a Doppler count interval T = doppler_count_s > 0, the white FM of the
 * count's mean frequency q_b / T (the drift output is then the frequency over one count, the
 * quantity the range rates measure; T = 0: the instantaneous smooth frequency). */
on_real on_clock_output_drift_variance(const on_clock_output* o, const on_config* cfg);

#ifdef __cplusplus
}
#endif

#endif
