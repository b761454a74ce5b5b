/* The double-integrator closed loop of test_closed_loop.c. */
#ifndef CLOSED_LOOP_H
#define CLOSED_LOOP_H

#include "fc_status.h"

#define CL_ACCEL_LIMIT 4.0 /* m/s^2 per axis: below the start-up demand of the DFTE */

typedef struct {
    int literal;        /* 1: SPEC E20 configuration */
    double accel_limit; /* m/s^2 per axis on the virtual control; 0: none */
    float sigma0;       /* < 0: the default */
    double t_end, t_from;
    int without_x2;     /* 1: X2 off, (16)/(22) as printed (their lag is the subject) */
} cl_config;

typedef struct {
    fc_status init_status;
    int nonfinite;
    double leader_form_err_max;     /* over [t_from, t_end] */
    double leader_form_err_at_from; /* at t_from */
    double follower_hull_dist_max;  /* over [t_from, t_end] */
    double max_dhat_err;            /* max |d^ - d| over the run */
    double convergence_time;        /* first t after which leaders stay < 5 m; -1 never */
    double leader_est_err_last;     /* max over leaders of |p~ - p0 - h| at the end */
    double leader_track_err_last;   /* max over leaders of |p - p~| at the end */
    double max_s; /* max |s| (25) = |q - q(0) - integral| over UAVs, channels, [t_from, t_end] */
} cl_result;

cl_result run_closed_loop(const cl_config *cfg);

#endif
