/*
 * switching: the sliding-mode switching control u_sw of the lower layer, per channel.
 *
 * AESTW (default), eqs (27)-(29), with per-channel adaptive gains (SPEC E9):
 *   u_sw = -l1 sig^s1(s) - integral( l2 sig^s2(s) ),   s2 = 2 s1 - 1        (27)
 *   l2   = (s1/2) eps (l1 + eps) + chi                                       (29)
 * and one of two adaptive laws for l1:
 *   FC_ADAPT_PAPER (28, as printed; SPEC E20): l1' = r while |s_j| >= ds, else 0,
 *       with r = w1 v1 ((s1 - s2)/(2 s1 v1))^((s1 + s2)/(2 s1)) (about 1.73 /s);
 *       never lowers l1 and, at dt = 0.01 s under faults, runs away (SPEC sec 8).
 *   FC_ADAPT_DEADZONE_LEAK (default, SPEC E21): the same growth while |s_j| >= ds
 *       (ds = 0.05); while all three channels are inside the band, l1 leaks back,
 *       l1' = -rho (l1 - l1(0)); l1 <= l1_max, and init refuses
 *       l1_max > 0.6 * 2 ds^(1 - s1) / dt (the discrete-time bound of E21).
 *
 * Comparison laws of sec 4.3 (SPEC E16), fixed gains:
 *   STA  [43]: u_sw = -k1 sig^0.5(s) - integral( k2 sgn(s) )
 *   FSTA [44]: u_sw = -k1 sig^0.5(s) - k2 s - integral( k3 sgn(s) + k4 s )
 *
 * Value ranges: l1 in [l1(0), l1_max] (default 5..49), l2 = (29) of l1 (< 200),
 * the integral term an acceleration (|.| < 30 m/s^2 with the repairs).
 */
#ifndef FC_SWITCHING_H
#define FC_SWITCHING_H

#include "fc_math.h"
#include "fc_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    FC_SW_AESTW = 0,
    FC_SW_STA = 1,
    FC_SW_FSTA = 2
} fc_switching_law;

typedef enum {
    FC_ADAPT_DEADZONE_LEAK = 0, /* default, SPEC E21 */
    FC_ADAPT_PAPER = 1          /* (28) as printed */
} fc_adaptation;

typedef struct {
    fc_switching_law law;
    fc_adaptation adaptation;
    float sigma1;    /* (0.5, 1) */
    float sigma2;    /* 2 sigma1 - 1, checked to 1e-3 */
    float l1_init;   /* l1(0) > 0 */
    float w1, v1;    /* > 0 */
    float chi;       /* > 0 */
    float epsilon;   /* > 1/sigma1 */
    float delta_s;   /* dead zone, > 0 */
    float leak_rate; /* rho >= 0, 1/s (DEADZONE_LEAK only) */
    float l1_max;    /* clamp (DEADZONE_LEAK only), l1_init <= l1_max <= E21 bound */
    float sta_k[4];  /* STA: k1, k2; FSTA: k1..k4; all > 0 for the law in use */
} fc_switching_params;

typedef struct {
    fc_switching_params p;
    float growth_rate;  /* r of (28), precomputed at init */
    fc_vec3 l1, l2;     /* per-channel gains (STA/FSTA: the fixed k1, k2) */
    fc_vec3 integral;   /* the integral term of (27) / of STA / of FSTA */
} fc_switching_state;

/* dt is the controller step, needed for the E21 clamp bound. */
fc_status fc_switching_init(fc_switching_state *st, const fc_switching_params *p, float dt);
/* The discrete-time bound of SPEC E21: 0.6 * 2 ds^(1 - s1) / dt. */
float fc_switching_l1_bound(float delta_s, float sigma1, float dt);
/* u_sw at the current state and s; then advances the integral and the gains by dt. */
fc_vec3 fc_switching_step(fc_switching_state *st, fc_vec3 s, float dt);

#ifdef __cplusplus
}
#endif

#endif /* FC_SWITCHING_H */
