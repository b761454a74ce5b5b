/*
 * nitsm: the nonlinear integral terminal sliding surface (25) and the
 * equivalent control (26) of the lower layer.
 *
 *   s_i    = q_i - q_i(0) - integral( u_eq,i )                          (25)
 *   u_eq,i = -l3 sig^b1( sum_j a_ij (e_p,i - e_p,j) )
 *            -l4 sig^b2( sum_j a_ij (e_q,i - e_q,j) ) + q~_i'           (26)
 * with the tracking errors e_p = p - p~, e_q = q - q~ of this UAV and its
 * neighbours (the target contributes e = 0 with weight a_i0), beta2 = 2 b1/(b1 + 1),
 * and q~_i' taken from the DFTE's own right-hand side (SPEC E7).
 *
 * Anti-windup (SPEC E17, default): the integral of (25) integrates
 * u_eq + (u_ach - u), the back-calculation of the shortfall of the saturated
 * command; an identity while nothing saturates. The literal form (SPEC E20)
 * integrates u_eq alone.
 *
 * Value ranges: s is a velocity error (|s| < 50 m/s at start-up, < 1 m/s when
 * converged); the integral is a velocity (< 100 m/s).
 */
#ifndef FC_NITSM_H
#define FC_NITSM_H

#include "fc_math.h"
#include "fc_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_NITSM_BACK_CALCULATION = 0, /* default, SPEC E17 */
    FC_NITSM_LITERAL = 1           /* (25) as printed, SPEC E20 */
} fc_nitsm_integral;

typedef struct {
    float beta1;  /* (0, 1) */
    float beta2;  /* 2 beta1 / (beta1 + 1), checked to 1e-3 */
    float l3, l4; /* > 0 */
    fc_nitsm_integral integral;
} fc_nitsm_params;

/* A neighbour's tracking errors (target: zeros). */
typedef struct {
    fc_vec3 e_p; /* p_j - p~_j */
    fc_vec3 e_q; /* q_j - q~_j */
    float weight;
} fc_nitsm_neighbour;

typedef struct {
    fc_nitsm_params p;
    fc_vec3 q_initial; /* q_i(0) */
    fc_vec3 integral;  /* integral term of (25), starts at 0 (E8) */
} fc_nitsm_state;

fc_status fc_nitsm_init(fc_nitsm_state *st, const fc_nitsm_params *p, fc_vec3 q0);
/* Equivalent control (26) from own errors, neighbour errors and q~'. */
fc_vec3 fc_nitsm_equivalent(const fc_nitsm_state *st, fc_vec3 e_p, fc_vec3 e_q,
                            const fc_nitsm_neighbour *nb, int n, fc_vec3 q_est_dot);
/* The same from the error sums sum_j a_ij (e_p,i - e_p,j), sum_j a_ij (e_q,i - e_q,j),
 * for a caller that accumulates its neighbours without copying them. */
fc_vec3 fc_nitsm_equivalent_sums(const fc_nitsm_state *st, fc_vec3 sum_p, fc_vec3 sum_q,
                                 fc_vec3 q_est_dot);
/* Sliding variable (25) at measured velocity q. */
fc_vec3 fc_nitsm_surface(const fc_nitsm_state *st, fc_vec3 q);
/* Advance the integral of (25) by one step: u_eq, plus (u_ach - u_cmd) when
 * back-calculation is on. */
void fc_nitsm_step(fc_nitsm_state *st, fc_vec3 u_eq, fc_vec3 u_cmd, fc_vec3 u_ach, float dt);

#ifdef __cplusplus
}
#endif

#endif /* FC_NITSM_H */
