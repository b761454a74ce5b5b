/* Closed loop without plant physics: the 12-UAV canonical swarm as ideal double
 * integrators (p' = q, q' = u + d) tracking the cubic target; both layers
 * together, through the controller's law()/commit() halves, with the one-step
 * neighbour delay of the SITL. */
#include <math.h>
#include <string.h>

#include "fc_test.h"

#include "closed_loop.h"

/* The cubic target (SPEC E2): a climbing circle of this radius and turn rate. */
#define CUBIC_TURN_RADIUS 1500.0 /* m */
#define CUBIC_TURN_RATE 0.02     /* rad/s */

static void cubic_target(double t, double p[3], double q[3])
{
    const double r = CUBIC_TURN_RADIUS, w = CUBIC_TURN_RATE;
    double a = w * t - M_PI / 6.0;
    p[0] = r * sin(a);
    p[1] = 50 + t;
    p[2] = r * cos(a);
    q[0] = r * w * cos(a);
    q[1] = 1;
    q[2] = -r * w * sin(a); /* SPEC E2: 30 m/s */
}

/* The model disturbance of sec 4.1 (E11): amplitudes g [0.1, 0.15, 0.15], angular rate 0.1 pi. */
#define DIST_G 9.81
#define DIST_RATE (0.1 * M_PI) /* rad/s */
static const double dist_amplitude[3] = {0.1 * DIST_G, 0.15 * DIST_G, 0.15 * DIST_G};

static void model_disturbance(int id, double t, double d[3])
{
    double a = DIST_RATE * t + (id - 1) * M_PI / 6.0;
    d[0] = dist_amplitude[0] * cos(a);
    d[1] = dist_amplitude[1] * cos(a);
    d[2] = dist_amplitude[2] * sin(a);
}

/* Bound of |d^ - d| over a run, per channel, from the FTESO's gains and the disturbance.
 * The FTESO (24) for kappa = 1 (a12 = 1) is the linear extended state observer; with
 * e_p = p - p^, e_q = q - q^, e_d = d - d^ (p'' = u + d, the observer fed the u the double
 * integrator applies):
 *   e_p' = e_q - k1 e_p,  e_q' = e_d - k2 e_p,  e_d' = d' - k3 e_p,
 * characteristic polynomial s^3 + k1 s^2 + k2 s + k3 = (s + w)^3 for the default gains
 * (18, 108, 216: w = 6 /s, checked below). e_d(0) and d' enter e_d through the same
 *   H(s) = (s^2 + k1 s + k2) / (s + w)^3 = 1/(s + w) + w/(s + w)^2 + w^2/(s + w)^3,
 *   h(t) = e^(-w t) (1 + w t + (w t)^2 / 2),
 * which is positive and decreasing (h' = -w^3 t^2 / 2 e^(-w t)) from h(0) = 1, with
 * ||h||_1 = H(0) = 3/w. So |e_d(t)| <= h(t) |e_d(0)| + ||h||_1 sup|d'|, and with E8's
 * start (p^ = p, q^ = q, d^ = 0: e_d(0) = d(0), |d(0)| <= A) and |d'| <= A rate:
 *   |d^ - d| <= A (1 + 3 rate / w)  per channel of amplitude A.
 * Paper values: 1.4715 (1 + 0.157) = 1.703 m/s^2 in the 0.15 g channels. That is the
 * linear observer's bound; at kappa = 1/2 the same gains act through sig^(3/4) and
 * sig^(1/2) of e_p, which here stays far below 1 m, where |e|^a > |e|: stronger
 * corrections than the linear ones, so the linear bound is used for it (the peak is the
 * start-up error |d(0)| itself, the observer never exceeding it afterwards). A controller
 * that reads an actuator shortfall as disturbance (the wind-up below) breaks it at once. */
static double dhat_error_bound(const fc_fteso_params *f)
{
    double w = cbrt((double)f->k3), worst = 0.0;
    int c;
    ck_assert_msg(fabs((double)f->k1 - 3.0 * w) < 1e-6 * w && fabs((double)f->k2 - 3.0 * w * w) < 1e-6 * w * w,
                  "FTESO gains %.3f %.3f %.3f are not (s + w)^3", (double)f->k1, (double)f->k2,
                  (double)f->k3);
    for (c = 0; c < 3; ++c) {
        worst = fmax(worst, dist_amplitude[c] * (1.0 + 3.0 * DIST_RATE / w));
    }
    return worst;
}

cl_result run_closed_loop(const cl_config *cfg)
{
    const double accel_limit = cfg->accel_limit, t_from = cfg->t_from;
    static fc_controller ctl[CANON_N];
    fc_neighbour_msg prev[CANON_N], cur[CANON_N];
    double p[CANON_N][3], q[CANON_N][3];
    cl_result r;
    const float dt = 0.01f;
    int i, k, step, n_steps = (int)(cfg->t_end / dt + 0.5);
    memset(&r, 0, sizeof r);
    r.convergence_time = -1.0;
    for (i = 0; i < CANON_N; ++i) {
        fc_controller_params cp;
        if (cfg->literal) {
            fc_controller_literal_params(&cp);
        } else {
            fc_controller_default_params(&cp);
        }
        canon_topology_params(i + 1, &cp);
        if (cfg->sigma0 >= 0.0f) {
            cp.dfte.sigma0 = cfg->sigma0;
        }
        if (cfg->without_x2) {
            cp.accest.enabled = false;
        }
        canon_cubic_formation(i + 1, &cp.formation);
        for (k = 0; k < 3; ++k) {
            p[i][k] = canon_p0[i][k];
            q[i][k] = k == 0 ? 20.0 : 0.0;
        }
        r.init_status = fc_controller_init(&ctl[i], &cp,
                                           fc_v3((float)p[i][0], (float)p[i][1], (float)p[i][2]),
                                           fc_v3((float)q[i][0], (float)q[i][1], (float)q[i][2]));
        if (r.init_status != FC_OK) {
            return r;
        }
    }
    for (step = 0; step < n_steps; ++step) {
        double t = step * (double)dt, tp[3], tq[3], worst_form = 0.0, worst_est = 0.0, worst_track = 0.0;
        double acc[CANON_N][3];
        cubic_target(t, tp, tq);
        for (i = 0; i < CANON_N; ++i) {
            fc_sensors s;
            fc_telemetry tel;
            fc_vec3 u, ua;
            double d[3];
            memset(&s, 0, sizeof s);
            s.step = (uint32_t)step;
            s.p = fc_v3((float)p[i][0], (float)p[i][1], (float)p[i][2]);
            s.q = fc_v3((float)q[i][0], (float)q[i][1], (float)q[i][2]);
            s.airspeed = 20.0f;
            s.target_valid = ctl[i].p.hears_target;
            s.target_p = fc_v3((float)tp[0], (float)tp[1], (float)tp[2]);
            s.target_q = fc_v3((float)tq[0], (float)tq[1], (float)tq[2]);
            u = fc_v3(NAN, NAN, NAN); /* stays so if the law holds (it must not here) */
            (void)fc_controller_law(&ctl[i], &s, step > 0 ? prev : 0, step > 0 ? CANON_N : 0, &u,
                                    &tel);
            ua = u;
            if (accel_limit > 0.0) {
                for (k = 0; k < 3; ++k) {
                    ua.v[k] = fc_satf(u.v[k], (float)-accel_limit, (float)accel_limit);
                }
            }
            (void)fc_controller_commit(&ctl[i], ua, &tel);
            fc_controller_message(&ctl[i], &cur[i]);
            if (!fc_v3_isfinite(u)) {
                r.nonfinite = 1;
            }
            if (t >= t_from) {
                for (k = 0; k < 3; ++k) {
                    r.max_s = fmax(r.max_s, fabs((double)tel.s.v[k]));
                }
            }
            model_disturbance(i + 1, t, d);
            for (k = 0; k < 3; ++k) {
                acc[i][k] = ua.v[k] + d[k];
                r.max_dhat_err = fmax(r.max_dhat_err, fabs(tel.d_hat.v[k] - d[k]));
            }
            if (i < CANON_LEADERS) {
                double e = 0.0, ee = 0.0, et = 0.0;
                for (k = 0; k < 3; ++k) {
                    e += pow(p[i][k] - tp[k] - tel.h.v[k], 2);
                    ee += pow(tel.p_est.v[k] - tp[k] - tel.h.v[k], 2);
                    et += pow(p[i][k] - tel.p_est.v[k], 2);
                }
                worst_form = fmax(worst_form, sqrt(e));
                worst_est = fmax(worst_est, sqrt(ee));
                worst_track = fmax(worst_track, sqrt(et));
            }
        }
        if (worst_form >= 5.0) {
            r.convergence_time = -1.0;
        } else if (r.convergence_time < 0.0) {
            r.convergence_time = t;
        }
        r.leader_est_err_last = worst_est;
        r.leader_track_err_last = worst_track;
        if (t >= t_from) {
            if (r.leader_form_err_max == 0.0) {
                r.leader_form_err_at_from = worst_form;
            }
            r.leader_form_err_max = fmax(r.leader_form_err_max, worst_form);
        }
        if (t >= t_from && step % 100 == 0) { /* containment, checked once a second */
            for (i = CANON_LEADERS; i < CANON_N; ++i) {
                r.follower_hull_dist_max = fmax(
                    r.follower_hull_dist_max, hull_distance((const double(*)[3])p, CANON_LEADERS, p[i]));
            }
        }
        for (i = 0; i < CANON_N; ++i) {
            for (k = 0; k < 3; ++k) { /* exact double integrator under a held input */
                p[i][k] += (double)dt * q[i][k] + 0.5 * (double)dt * (double)dt * acc[i][k];
                q[i][k] += (double)dt * acc[i][k];
            }
        }
        memcpy(prev, cur, sizeof prev);
    }
    return r;
}

/* ||M^-1||_inf of the leaders' pinned Laplacian M = L_ll + diag(a_i0) (the matrix of the
 * sums of (16) and (26) over the leaders: sum_i = (M x)_i for x_i = own - reference). */
static double leader_inverse_norm(void)
{
    double a[CANON_N + 1][CANON_N + 1], m[CANON_LEADERS * CANON_LEADERS],
        inv[CANON_LEADERS * CANON_LEADERS], worst = 0.0;
    int i, j;
    canon_adjacency(a);
    for (i = 0; i < CANON_LEADERS; ++i) {
        double degree = a[i + 1][0];
        for (j = 0; j < CANON_LEADERS; ++j) {
            m[i * CANON_LEADERS + j] = i == j ? 0.0 : -a[i + 1][j + 1];
            inv[i * CANON_LEADERS + j] = i == j ? 1.0 : 0.0;
            degree += i == j ? 0.0 : a[i + 1][j + 1];
        }
        m[i * CANON_LEADERS + i] = degree;
    }
    ck_assert(solve_dense(CANON_LEADERS, CANON_LEADERS, m, inv));
    for (i = 0; i < CANON_LEADERS; ++i) {
        double row = 0.0;
        for (j = 0; j < CANON_LEADERS; ++j) {
            row += fabs(inv[i * CANON_LEADERS + j]);
        }
        worst = fmax(worst, row);
    }
    return worst;
}

/* The leaders' formation error |p - p0 - h| once the transient is over, derived from the
 * gains (the one mechanism that does not decay: the estimator's lag, SPEC sec 8 cause 1).
 * Quasi-static (the references turn with periods of 314 s, slow against both loops), per
 * channel c, with a_c the reference acceleration |q0' + h''|_c <= |q0'| + |h''|, M the
 * pinned Laplacian of the leaders and N = ||M^-1||_inf:
 *  (16), velocity: q~' = -m2 sig^s0(sum_q) must equal a, so |sum_q| = (a/m2)^(1/s0) and
 *    |q~ - q0 - h'| <= N (a/m2)^(1/s0) =: V;
 *  (16), position: p~' = q0 + h' needs m1 sig^s0(sum_p) = q~ - q0 - h', so the estimate is
 *    off by |p~ - p0 - h| <= N (V/m1)^(1/s0);
 *  the lower layer tracks p~, whose rate is p~' = q~ - m1 sig^s0(sum_p): e_p = p - p~ at rest
 *    needs e_q = -(q~ - q0 - h'), i.e. M e_q = -sum_q, and (26) at rest (the sliding mode
 *    holding, |s| <= delta_s: asserted) l3 sig^b1(M e_p) = -l4 sig^b2(M e_q), so
 *    |e_p| <= N ((l4/l3) (a/m2)^(b2/s0))^(1/b1).
 * |p - p0 - h| <= |e_p| + |p~ - p0 - h| per channel; only the two horizontal channels
 * accelerate (the climb is uniform): sqrt(2) times the channel's bound. Paper gains:
 * 5.08 + 0.19 m per channel, 7.45 m (the estimate 0.26 m; measured 0.10 m at 200 s);
 * measured 3.03 m over 150-200 s, 3.73 m over
 * 150-500 s (the residual swings with the turn, period ~160 s; with a straight target it
 * falls to 0.03 m). With sigma0 = 0.25 the lag term is 0.42 m but 0.98 m are measured:
 * there another effect (the estimator's discrete-time chattering, ~0.1 m in p~ at either
 * sigma0) dominates, which this bound does not cover, so that case stays comparative. */
typedef struct {
    double estimate;  /* |p~ - p0 - h| */
    double formation; /* |p - p0 - h| */
} lag_bounds;

static lag_bounds lag_formation_bound(const fc_controller_params *p)
{
    fc_formation_params ring;
    double n = leader_inverse_norm(), m1 = (double)p->dfte.kp, m2 = (double)p->dfte.kv;
    double s0 = (double)p->dfte.sigma0, l3 = (double)p->nitsm.l3, l4 = (double)p->nitsm.l4;
    double b1 = (double)p->nitsm.beta1, b2 = (double)p->nitsm.beta2, a, v, track, estimate;
    lag_bounds b;
    canon_cubic_formation(1, &ring);
    a = CUBIC_TURN_RADIUS * CUBIC_TURN_RATE * CUBIC_TURN_RATE +
        (double)ring.radius * (double)ring.rate * (double)ring.rate;
    v = n * pow(a / m2, 1.0 / s0);
    estimate = n * pow(v / m1, 1.0 / s0);
    track = n * pow(l4 / l3 * pow(a / m2, b2 / s0), 1.0 / b1);
    b.estimate = sqrt(2.0) * estimate;
    b.formation = sqrt(2.0) * (track + estimate);
    return b;
}

START_TEST(swarm_reaches_formation_and_containment_by_150s)
{
    /* the default configuration, paper gains (sigma0 = 0.5) */
    cl_config cfg = {0, 0.0, -1.0f, 200.0, 150.0, 0};
    cl_result r = run_closed_loop(&cfg);
    fc_controller_params prm;
    lag_bounds bound;
    fc_controller_default_params(&prm);
    bound = lag_formation_bound(&prm);
    ck_assert_int_eq(r.init_status, FC_OK);
    ck_assert(!r.nonfinite);
    /* the premise of the bound: the sliding mode holds over the window */
    ck_assert_msg(r.max_s < (double)prm.switching.delta_s, "|s| max %.4f m/s", r.max_s);
    ck_assert_msg(r.leader_form_err_max < bound.formation,
                  "leaders' formation error over 150-200 s: %.3f m (bound %.3f m)",
                  r.leader_form_err_max, bound.formation);
    ck_assert_msg(r.leader_est_err_last < bound.estimate,
                  "leaders' DFTE error at 200 s: %.3f m (bound %.3f m)", r.leader_est_err_last,
                  bound.estimate);
    ck_assert_msg(r.follower_hull_dist_max < 1e-2, "follower distance to hull: %.4f m",
                  r.follower_hull_dist_max);
    ck_assert(r.convergence_time > 0.0 && r.convergence_time < 150.0);
}
END_TEST

START_TEST(a_smaller_sigma0_shrinks_the_estimator_lag_residual)
{
    /* sigma0 = 0.25, inside the paper's recommended [0.25, 0.5]: the lag (a/m2)^(1/sigma0)
     * and with it the residual of lag_formation_bound shrink; what is left is the part
     * that bound does not cover (see there), so the check is against the paper gains' run */
    cl_config cfg = {0, 0.0, 0.25f, 200.0, 150.0, 1};
    cl_config paper = {0, 0.0, -1.0f, 200.0, 150.0, 1};
    cl_result r = run_closed_loop(&cfg), r_paper = run_closed_loop(&paper);
    ck_assert_int_eq(r.init_status, FC_OK);
    ck_assert_msg(r.leader_form_err_max < 0.5 * r_paper.leader_form_err_max,
                  "sigma0 = 0.25: %.3f m, sigma0 = 0.5: %.3f m", r.leader_form_err_max,
                  r_paper.leader_form_err_max);
    ck_assert(r.follower_hull_dist_max < 1e-2);
}
END_TEST

START_TEST(with_acceleration_limits_the_literal_design_winds_up_and_the_default_does_not)
{
    cl_config dcfg = {0, CL_ACCEL_LIMIT, -1.0f, 200.0, 150.0, 0};
    cl_config lcfg = {1, CL_ACCEL_LIMIT, -1.0f, 200.0, 150.0, 0};
    cl_result def = run_closed_loop(&dcfg);
    cl_result lit = run_closed_loop(&lcfg);
    fc_controller_params def_params;
    fc_controller_default_params(&def_params);
    ck_assert_int_eq(def.init_status, FC_OK);
    ck_assert_int_eq(lit.init_status, FC_OK);
    /* default: converges despite the limit; the FTESO never mistakes the
     * shortfall for disturbance */
    ck_assert_msg(def.leader_form_err_max < lag_formation_bound(&def_params).formation,
                  "default: %.3f m", def.leader_form_err_max);
    ck_assert_msg(def.max_dhat_err < dhat_error_bound(&def_params.fteso),
                  "default: |d^ - d| peak %.3f (bound %.3f)", def.max_dhat_err,
                  dhat_error_bound(&def_params.fteso));
    /* literal: the observer reads the shortfall as disturbance (wind-up) */
    ck_assert_msg(lit.max_dhat_err > 10.0 * def.max_dhat_err,
                  "literal |d^ - d| peak %.2f vs default %.2f", lit.max_dhat_err, def.max_dhat_err);
    /* and the swarm never comes together */
    ck_assert_msg(lit.leader_form_err_max > 100.0, "literal: %.1f m", lit.leader_form_err_max);
    /* the control case: the literal design without the limit does not wind up (s stays
     * inside its own dead zone) and comes together, so the limit is what winds it up */
    {
        cl_config ccfg = {1, 0.0, -1.0f, 200.0, 150.0, 0};
        cl_result ctl = run_closed_loop(&ccfg);
        fc_controller_params lp;
        fc_controller_literal_params(&lp);
        ck_assert_int_eq(ctl.init_status, FC_OK);
        ck_assert_msg(ctl.max_s < (double)lp.switching.delta_s,
                      "literal without a limit: |s| max %.4f m/s (delta_s %.4f)", ctl.max_s,
                      (double)lp.switching.delta_s);
        ck_assert_msg(ctl.convergence_time > 0.0 && ctl.convergence_time < 150.0,
                      "literal without a limit: converged at %.1f s", ctl.convergence_time);
        ck_assert_msg(ctl.max_dhat_err < dhat_error_bound(&lp.fteso),
                      "literal without a limit: |d^ - d| peak %.3f (bound %.3f)", ctl.max_dhat_err,
                      dhat_error_bound(&lp.fteso));
    }
    /* Wind-up itself: s = q - q(0) - integral of (25). The clipped acceleration can change
     * a velocity by at most accel_limit * t_end (800 m/s) over the run, so an |s| beyond
     * it is an integral holding velocity the aircraft never had: the literal design winds
     * up. The default (back-calculation, E17) keeps s inside the switching law's dead
     * zone delta_s (E21), where the sliding mode holds it. */
    ck_assert_msg(lit.max_s > CL_ACCEL_LIMIT * lcfg.t_end, "literal: |s| max %.1f m/s", lit.max_s);
    ck_assert_msg(def.max_s < 0.05, "default: |s| max %.4f m/s (delta_s 0.05)", def.max_s);
}
END_TEST

Suite *closed_loop_suite(void)
{
    Suite *s = suite_create("closed_loop");
    TCase *tc = tcase_create("double_integrators");
    tcase_set_timeout(tc, 300);
    tcase_add_test(tc, swarm_reaches_formation_and_containment_by_150s);
    tcase_add_test(tc, a_smaller_sigma0_shrinks_the_estimator_lag_residual);
    tcase_add_test(tc, with_acceleration_limits_the_literal_design_winds_up_and_the_default_does_not);
    suite_add_tcase(s, tc);
    return s;
}
