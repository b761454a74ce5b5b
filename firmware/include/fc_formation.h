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
 */
#ifndef FC_FORMATION_H
#define FC_FORMATION_H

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
} fc_formation_state;

fc_status fc_formation_init(fc_formation_state *st, const fc_formation_params *p);
/* Evaluate h, h', h'' at mission time t (s). Stateless: no integration drift. */
fc_formation_ref fc_formation_eval(const fc_formation_state *st, float t);

#ifdef __cplusplus
}
#endif

#endif /* FC_FORMATION_H */
