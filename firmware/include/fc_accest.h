/*
 * accest: the reference's acceleration estimated by the upper layer itself (project
 * extension X2, issue 13; derivation in docs/interpretations.md, "X2").
 *
 * (16)/(22) have no acceleration term: q~_i' = -kv sig^s0(sum_q) is the only thing that
 * moves q~, so a target accelerating at a0 is followed with the velocity lag that makes
 * kv |sum_q|^s0 = |a0| (2.4 m/s in the planar run). X2 adds an integral of the same
 * correction,
 *   q~_i' = -kv sig^s0(sum_q) + a^_i,   a^_i' = lambda (-kv sig^s0(sum_q)),
 * |a^_i| <= a_max (clipped), so that a^_i takes over the acceleration the correction
 * carried: at a constant a0 the only equilibrium is sum_q = 0, a^_i = a0 (+ h_i'' for a
 * leader) -- zero steady-state velocity lag, at every UAV (each integrates its own
 * correction; no message carries a^). Linearised per channel with the correction's slope
 * k, e' = -k e + (a^ - a0): s^2 + k s + lambda k, damping sqrt(k / lambda) / 2 >= 1 for
 * lambda <= k / 4. a^ also enters q~' for the NITSM's equivalent control (E7), which
 * then carries the reference's acceleration as feed-forward.
 *
 * Forward Euler at the controller's dt. Value ranges: a^ in [-a_max, a_max] per channel,
 * m/s^2 (a_max = 10 m/s^2 by default: more than the airframe's lateral 1.7 g at 60 deg of
 * bank; the planar target needs 1.5).
 */
#ifndef FC_ACCEST_H
#define FC_ACCEST_H

#include <stdbool.h>

#include "fc_math.h"
#include "fc_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    bool enabled;    /* false: a^ stays 0, (16)/(22) as printed */
    float rate;      /* lambda, 1/s, > 0 */
    float max_accel; /* a_max, m/s^2 per channel, > 0 */
} fc_accest_params;

/* The parameters live in the caller's (fc_controller_params): the state is a^ alone
 * (fc_controller's state must fit in 1 KiB). */
typedef struct {
    fc_vec3 accel; /* a^_i, m/s^2 */
} fc_accest_state;

fc_status fc_accest_init(fc_accest_state *st, const fc_accest_params *p);
/* a^ = 0 */
void fc_accest_reset(fc_accest_state *st);
/* One step with the DFTE's correction -kv sig^s0(sum_q) of this step (m/s^2); returns the
 * a^ to add to q~' for this step (the one before the update: explicit Euler). Non-finite
 * corrections leave a^ as is. */
fc_vec3 fc_accest_step(fc_accest_state *st, const fc_accest_params *p, fc_vec3 correction,
                       float dt);

#ifdef __cplusplus
}
#endif

#endif /* FC_ACCEST_H */
