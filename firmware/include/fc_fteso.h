/*
 * fteso: the finite-time extended state observer of the lower layer, eq (24):
 *   p^' = q^ + k1 sig^((k+1)/2)(p - p^)
 *   q^' = d^ + k2 sig^((k+1)/2)(p - p^) + u
 *   d^' =      k3 sig^k      (p - p^)
 * with kappa in (0, 1). The input u is, by default, the virtual control the
 * saturated command achieves (anti-windup, SPEC E15/E17); the literal paper
 * feeds the commanded one. Forward Euler; p^(0) = p(0), q^(0) = q(0), d^(0) = 0 (E8).
 *
 * Value ranges: p^ as positions, q^ as velocities, d^ an acceleration
 * (|d^| < 30 m/s^2 with the repairs; the literal design drives it to tens of m/s^2).
 */
#ifndef FC_FTESO_H
#define FC_FTESO_H

#include "fc_math.h"
#include "fc_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_FTESO_INPUT_ACHIEVED = 0, /* default, SPEC E17 */
    FC_FTESO_INPUT_COMMANDED = 1 /* literal paper, SPEC E15/E20 */
} fc_fteso_input;

typedef struct {
    float kappa; /* (0, 1) */
    float k1, k2, k3; /* > 0 */
    fc_fteso_input input;
} fc_fteso_params;

typedef struct {
    fc_fteso_params p;
    fc_vec3 p_hat, q_hat, d_hat;
} fc_fteso_state;

fc_status fc_fteso_init(fc_fteso_state *st, const fc_fteso_params *p, fc_vec3 p0, fc_vec3 q0);
/* One forward-Euler step with measured position p and virtual control u (m/s^2). */
void fc_fteso_step(fc_fteso_state *st, fc_vec3 p, fc_vec3 u, float dt);

#ifdef __cplusplus
}
#endif

#endif /* FC_FTESO_H */
