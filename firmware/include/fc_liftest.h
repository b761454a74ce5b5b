/*
 * liftest: estimation of the lift-coefficient offset (the angle-of-attack fault, in the
 * allocation's model) from the FTESO's lumped disturbance (project extension X1, issue 13;
 * derivation in docs/interpretations.md, "X1").
 *
 * Where the fault enters: an angle-of-attack bias b_a, an effectiveness loss eta_a (eq (6))
 * and an error of the airframe's C_L0, C_L^alpha all change the lift by
 *   dL = c qS,   c = C_L^alpha ((eta_a - 1) a + b_a) + dC_L0 + dC_L^alpha a
 * (eq (4)), along the normal-force direction n = R [0, cos phi, sin phi] (eq (2)). Its
 * acceleration, (qS/m) c n = c s with the allocation's sensitivity s = du/dC_L0, changes as
 * fast as the dynamic pressure does, which the lumped estimate d^ of (24) follows with a lag.
 * c itself is (nearly) constant: it is estimated here and put into the allocation's model
 * (C_L0 + c^), so the lumped term only has to cover d - (c - c^) s.
 *
 * The estimate is the normalised gradient of |d^ - (c - c^) s|^2 in c^ with d^ taken as the
 * residual of the model in force (X1.2):
 *   c^' = gamma clip((s . d^) / (s . s), +-c_max),   |c^| <= c_max (clipped: a projection),
 * so with d^ = (c - c^) s + w, c^' = gamma (c - c^) + gamma (s . w)/(s . s): a first-order
 * filter of time constant 1/gamma, the same at every airspeed (the qS of s cancels), as
 * long as |c - c^| <= c_max (always, from c^ = 0, for |c| <= c_max). The rate clip bounds
 * the change of the command X1 causes: |c^'| <= gamma c_max, so |d alpha| <= gamma c_max dt /
 * C_L^alpha per step (1.3e-4 rad with the defaults), whatever d^ at low airspeed. No update
 * where |s| < FC_LIFTEST_MIN_SENSITIVITY (the allocation held its command: s = 0).
 *
 * Forward Euler at the controller's dt. Value ranges: c^ in [-c_max, c_max] (dimensionless
 * C_L; c_max = 1.5 is a 3.7 deg alpha bias at the nominal C_L^alpha), s of 0.3 .. 40 m/s^2
 * per unit C_L over 5 .. 200 m/s.
 */
#ifndef FC_LIFTEST_H
#define FC_LIFTEST_H

#include <stdbool.h>

#include "fc_math.h"
#include "fc_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    bool enabled;  /* false: c^ stays 0 and the allocation's model is the nominal one */
    float rate;    /* gamma, 1/s, > 0: the filter's bandwidth (well below the FTESO's) */
    float max_offset; /* c_max > 0: bound of |c^| */
} fc_liftest_params;

/* The parameters live in the caller's (fc_controller_params): the state is c^ alone
 * (fc_controller's state must fit in 1 KiB). */
typedef struct {
    float offset; /* c^: lift-coefficient offset added to the model's C_L0 */
} fc_liftest_state;

/* Smallest |s| (m/s^2 per unit C_L) for an update: below it the allocation held. */
#define FC_LIFTEST_MIN_SENSITIVITY 1.0e-3f

fc_status fc_liftest_init(fc_liftest_state *st, const fc_liftest_params *p);
/* c^ = 0 (the model nominal again). */
void fc_liftest_reset(fc_liftest_state *st);
/* One step with the lumped estimate d_hat (m/s^2) and the allocation's sensitivity
 * s = du/dC_L0 (m/s^2) of the command just allocated; non-finite inputs leave c^ as is. */
void fc_liftest_step(fc_liftest_state *st, const fc_liftest_params *p, fc_vec3 d_hat,
                     fc_vec3 sensitivity, float dt);

#ifdef __cplusplus
}
#endif

#endif /* FC_LIFTEST_H */
