/*
 * formation: a leader's desired time-varying offset from the target, h_i(t)
 * (eq (15)/(16), Table 4), and its first two derivatives, evaluated on board
 * from mission time. The shape is a horizontal ring rotating at a constant rate:
 *
 *   h(t) = [R cos(w t + phase), height, R sin(w t + phase)]
 *
 * Cubic (Table 4):  R = 500 m, w = 0.02 rad/s, phase = (2i-1)pi/4, height = +25 m (i<=4) / -25 m.
 * Planar (SPEC E3): R = 400 m, w = 0.02 rad/s, phase = pi/2 + (i-1)pi/4, height = 50 m.
 * Followers carry a zero ring (R = 0, height = 0): h = 0.
 *
 * Value ranges: |h| <= sqrt(R^2 + height^2) (< 1e3 m), |h'| <= R w, |h''| <= R w^2.
 *
 * Long missions: the controller evaluates the ring at an integer step k, never at a
 * float time (a float t = k dt is off by 2.7 ms at 10 h and repeats from 2^24 steps).
 * The angle w k dt is kept as a fraction of a turn in 2^-64 units: the increment per
 * step w dt / 2pi is computed once at init from the exact float product w dt (integer
 * arithmetic), and k times it wraps modulo one turn for free in unsigned arithmetic,
 * so the phase at any step 0 .. 2^32 - 1 is within 2^-32 turn + one float rounding of
 * the exact one: the accuracy of the first minute, for 497 days at 100 Hz.
 */
#ifndef FC_FORMATION_H
#define FC_FORMATION_H

#include <stdint.h>

#include "fc_math.h"
#include "fc_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    float radius; /* R, m, >= 0 */
    float rate;   /* w, rad/s, |w| <= 10 */
    float phase;  /* rad, finite */
    float height; /* m, vertical (y) offset */
} fc_formation_params;

typedef struct {
    fc_vec3 h;     /* h_i(t), m */
    fc_vec3 h_dot; /* dh/dt, m/s */
    fc_vec3 h_ddot;/* d2h/dt2, m/s^2 */
} fc_formation_ref;

typedef struct {
    fc_formation_params p;
    float dt;          /* s, the step of fc_formation_at_step */
    uint32_t turn_hi;  /* w dt / 2pi per step, in 2^-64 turn: high word ... */
    uint32_t turn_lo;  /* ... and low word (two's complement for w < 0) */
} fc_formation_state;

/* dt: the controller step (s, finite, > 0). */
fc_status fc_formation_init(fc_formation_state *st, const fc_formation_params *p, float dt);
/* h, h', h'' at step k (mission time k dt), exact over the whole uint32 range of k. */
fc_formation_ref fc_formation_at_step(const fc_formation_state *st, uint32_t k);
/* h, h', h'' at a float time t (s), for short times only (tests, tools): the float
 * angle w t + phase loses a bit of phase per doubling of t. */
fc_formation_ref fc_formation_eval(const fc_formation_state *st, float t);

#ifdef __cplusplus
}
#endif

#endif /* FC_FORMATION_H */
