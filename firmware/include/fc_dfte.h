/*
 * dfte: the distributed finite-time estimator of the upper layer (paper sec 3.1).
 *
 * Leader i, eq (16):
 *   p~_i' = q~_i - m1 sig^s0( sum_j a_ij ((p~_i - h_i) - (p~_j - h_j)) )
 *   q~_i' =      - m2 sig^s0( sum_j a_ij ((q~_i - h_i') - (q~_j - h_j')) )
 * where j runs over the leader's neighbours and, for a leader that hears the
 * target, the target itself (p~_0 = p0, q~_0 = q0, h_0 = 0).
 *
 * Follower i, eq (22) (gains m3, m4; SPEC E6: m3 = m1, m4 = m2):
 *   p~_i' = q~_i - m3 sig^s0( sum_j a_ij (p~_i - p~_j) )
 *   q~_i' =      - m4 sig^s0( sum_j a_ij (q~_i - q~_j) )
 *
 * (16) has no acceleration term: q~ lags q0 + h' by about (|q0' + h''|/m2)^(1/s0)
 * in steady state (SPEC sec 8, cause 1).
 *
 * sigma0 = 0 gives the sliding-mode estimator of [40-42] (Remark 4). Forward
 * Euler at the caller's fixed dt. Initial state p~(0) = p(0), q~(0) = q(0) (SPEC E8).
 *
 * Value ranges: p~ as positions (|p~| < 1e4 m), q~ as velocities (< 100 m/s);
 * the consensus sums reach ~1e3 m (position) and ~50 m/s (velocity) at start-up.
 */
#ifndef FC_DFTE_H
#define FC_DFTE_H

#include <stdbool.h>

#include "fc_formation.h"
#include "fc_math.h"
#include "fc_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    float sigma0;      /* [0, 1): 0 = sliding-mode estimator */
    float kp;          /* m1 (leader) or m3 (follower), > 0 */
    float kv;          /* m2 (leader) or m4 (follower), > 0 */
    bool use_offsets;  /* true for leaders (16): neighbours' h_j enter the sums */
} fc_dfte_params;

/* What one neighbour (or the target) contributes to the sums. */
typedef struct {
    fc_vec3 p_est;  /* p~_j (target: p0) */
    fc_vec3 q_est;  /* q~_j (target: q0) */
    fc_vec3 h;      /* h_j (target and followers: 0) */
    fc_vec3 h_dot;  /* h_j' */
    float weight;   /* a_ij > 0 */
} fc_dfte_neighbour;

typedef struct {
    fc_dfte_params p;
    fc_vec3 p_est;  /* p~_i */
    fc_vec3 q_est;  /* q~_i */
} fc_dfte_state;

typedef struct {
    fc_vec3 p_dot;  /* p~_i' at the current state */
    fc_vec3 q_dot;  /* q~_i' at the current state: exact q~' for the NITSM (SPEC E7) */
} fc_dfte_rates;

fc_status fc_dfte_init(fc_dfte_state *st, const fc_dfte_params *p, fc_vec3 p0, fc_vec3 q0);
/* The consensus sums of (16)/(22), sum_j a_ij ((p~_i - h_i) - (p~_j - h_j)) and its q
 * counterpart (without offsets for followers), accumulated one neighbour at a time so
 * that a caller can add its neighbours without copying them. */
typedef struct {
    fc_vec3 own_p, own_q; /* p~_i - h_i, q~_i - h_i' (followers: p~_i, q~_i) */
    fc_vec3 sum_p, sum_q;
} fc_dfte_sums;
void fc_dfte_sums_begin(const fc_dfte_state *st, const fc_formation_ref *ref, fc_dfte_sums *s);
/* Inline: called once per neighbour per step, its body is a few FPU instructions (and a
 * follower's unused offsets are then not computed at all). */
static inline void fc_dfte_sums_add(const fc_dfte_state *st, fc_dfte_sums *s, fc_vec3 p_est,
                                    fc_vec3 q_est, fc_vec3 h, fc_vec3 h_dot, float weight)
{
    if (st->p.use_offsets) {
        p_est = fc_v3_sub(p_est, h);
        q_est = fc_v3_sub(q_est, h_dot);
    }
    s->sum_p = fc_v3_axpy(s->sum_p, weight, fc_v3_sub(s->own_p, p_est));
    s->sum_q = fc_v3_axpy(s->sum_q, weight, fc_v3_sub(s->own_q, q_est));
}
/* The right-hand side of (16)/(22) from the sums, and one forward-Euler step with it. */
fc_dfte_rates fc_dfte_rates_of(const fc_dfte_state *st, const fc_dfte_sums *s);
fc_dfte_rates fc_dfte_step_sums(fc_dfte_state *st, const fc_dfte_sums *s, float dt);
/* Right-hand side of (16)/(22) at the current state; nothing is advanced. */
fc_dfte_rates fc_dfte_rates_at(const fc_dfte_state *st, const fc_formation_ref *ref,
                               const fc_dfte_neighbour *nb, int n);
/* One forward-Euler step of length dt; returns the rates it used. */
fc_dfte_rates fc_dfte_step(fc_dfte_state *st, const fc_formation_ref *ref,
                           const fc_dfte_neighbour *nb, int n, float dt);

#ifdef __cplusplus
}
#endif

#endif /* FC_DFTE_H */
