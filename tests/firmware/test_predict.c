/* D1 (docs/interpretations.md): a neighbour message of age a is brought to step k to
 * first order, x(k) = x(k - a) + a dt x'(k - a), for every field it carries. A neighbour
 * whose fields move at constant rates is then seen exactly: a controller that predicts a
 * message of age a must act exactly like one that does not predict and is handed the
 * neighbour's true step-k values. */
#include <string.h>

#include "fc_test.h"

enum { AGE = 30, K = 100, RECEIVER = 2, SENDER = 1 };

/* which of the rates the message carries beyond its own fields is non-zero */
enum { RATE_NONE, RATE_Q_EST_DOT, RATE_H_DDOT, RATE_E_Q_DOT, N_RATE_CASES };
static const char *const case_name[N_RATE_CASES] = {
    "p~, h, e_p (rates q~, h', e_q)", "q~ (rate q~')", "h' (rate h'')", "e_q (rate e_q')"};

/* UAV 1's message of step K - AGE, every field non-zero, one of the extra rates set. */
static fc_neighbour_msg moving_neighbour(int which)
{
    fc_neighbour_msg m = canon_message(SENDER, (uint32_t)(K - AGE));
    m.h = fc_v3(300.0f, 25.0f, -200.0f);
    m.h_dot = fc_v3(4.0f, 0.0f, 6.0f);
    m.e_q = fc_v3(0.3f, -0.2f, 0.1f);
    m.q_est_dot = which == RATE_Q_EST_DOT ? fc_v3(0.5f, -0.1f, 0.2f) : fc_v3_zero();
    m.h_ddot = which == RATE_H_DDOT ? fc_v3(0.1f, 0.0f, -0.15f) : fc_v3_zero();
    m.e_q_dot = which == RATE_E_Q_DOT ? fc_v3(0.4f, 0.2f, -0.3f) : fc_v3_zero();
    return m;
}

/* The same neighbour's values at step K, sent at K - 1 (each field moved by lead x';
 * e_q by eq_steps dt e_q'). */
static fc_neighbour_msg at_step_k(const fc_neighbour_msg *m, float dt, int eq_steps)
{
    fc_neighbour_msg n = *m;
    float lead = (float)AGE * dt;
    n.step = (uint32_t)(K - 1);
    n.p_est = fc_v3_axpy(m->p_est, lead, m->q_est);
    n.q_est = fc_v3_axpy(m->q_est, lead, m->q_est_dot);
    n.h = fc_v3_axpy(m->h, lead, m->h_dot);
    n.h_dot = fc_v3_axpy(m->h_dot, lead, m->h_ddot);
    n.e_p = fc_v3_axpy(m->e_p, lead, m->e_q);
    n.e_q = fc_v3_axpy(m->e_q, (float)eq_steps * dt, m->e_q_dot);
    return n;
}

typedef struct {
    fc_vec3 u, p_est, q_est; /* the law's output and the DFTE state after it */
} law_out;

/* The law of the receiver at step K on message m; e_q' followed over at most `horizon`
 * steps of the message's age. */
static law_out run_law(bool predict, const fc_neighbour_msg *m, uint32_t horizon)
{
    fc_controller c;
    fc_controller_params p = canon_params(RECEIVER);
    fc_sensors s = canon_sensors((uint32_t)K, RECEIVER);
    law_out o;
    p.max_neighbour_age = 2u * AGE;
    p.predict_neighbours = predict;
    p.error_rate_horizon = horizon;
    ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
    c.next_step = (uint32_t)K; /* as after steps 0 .. K - 1 */
    ck_assert_int_eq(fc_controller_law(&c, &s, m, 1, &o.u, 0), FC_OK);
    o.p_est = c.dfte.p_est;
    o.q_est = c.dfte.q_est;
    return o;
}

static float max_abs_diff(const law_out *a, const law_out *b)
{
    float d = 0.0f;
    int i;
    for (i = 0; i < 3; ++i) {
        d = fc_maxf(d, fc_absf(a->u.v[i] - b->u.v[i]));
        d = fc_maxf(d, fc_absf(a->p_est.v[i] - b->p_est.v[i]));
        d = fc_maxf(d, fc_absf(a->q_est.v[i] - b->q_est.v[i]));
    }
    return d;
}

/* Case i's message of age AGE, and the law on the neighbour's true step-k values (e_q
 * moved over eq_steps). */
static law_out truth_of_case(int i, fc_neighbour_msg *old, int eq_steps)
{
    fc_controller_params p = canon_params(RECEIVER);
    fc_neighbour_msg now;
    *old = moving_neighbour(i);
    now = at_step_k(old, p.dt, eq_steps);
    return run_law(false, &now, 1u); /* predict off: the horizon is unused */
}

START_TEST(every_field_is_predicted_to_first_order)
{
    fc_neighbour_msg old;
    law_out truth = truth_of_case(_i, &old, AGE);
    law_out predicted = run_law(true, &old, 2u * AGE); /* the horizon does not bind */
    /* the same float operations (the prediction's axpy with the same lead): bit for bit */
    ck_assert_msg(max_abs_diff(&predicted, &truth) == 0.0f,
                  "%s: the prediction of an age-%d message differs from the true step-k values "
                  "by %g", case_name[_i], AGE, (double)max_abs_diff(&predicted, &truth));
}
END_TEST

/* The comparison above can fail: each case's motion changes what the controller does
 * when it is not predicted. */
START_TEST(the_motion_of_each_case_matters)
{
    fc_neighbour_msg old, no_rate;
    law_out truth = truth_of_case(_i, &old, AGE);
    law_out unpredicted = run_law(false, &old, 1u);
    if (_i != RATE_NONE) {
        /* the same message but for the one rate: without its term the law differs */
        law_out without = truth_of_case(RATE_NONE, &no_rate, AGE);
        ck_assert_msg(max_abs_diff(&without, &truth) > 0.0f, "%s: the rate has no effect",
                      case_name[_i]);
    }
    ck_assert_msg(max_abs_diff(&unpredicted, &truth) > 0.0f, "%s: the age has no effect",
                  case_name[_i]);
}
END_TEST

/* e_q' is followed over at most error_rate_horizon steps of the age: a message of age AGE
 * with horizon H acts as the neighbour's e_q moved by H dt e_q' (and every other field by
 * AGE dt of its rate). */
START_TEST(the_error_rate_is_followed_over_its_horizon_only)
{
    static const int horizons[] = {1, 5, AGE - 1, AGE};
    const int horizon = horizons[_i];
    fc_neighbour_msg old;
    law_out truth = truth_of_case(RATE_E_Q_DOT, &old, horizon);
    law_out predicted = run_law(true, &old, (uint32_t)horizon);
    ck_assert_msg(max_abs_diff(&predicted, &truth) == 0.0f, "horizon %d: off by %g", horizon,
                  (double)max_abs_diff(&predicted, &truth));
}
END_TEST

/* A rate outside the airframe's bounds is not used (the plausibility gate of the fields). */
START_TEST(implausible_rates_are_refused)
{
    fc_controller c;
    fc_controller_params p = canon_params(RECEIVER);
    fc_sensors s = canon_sensors((uint32_t)K, RECEIVER);
    fc_telemetry t;
    fc_vec3 u;
    fc_neighbour_msg m = moving_neighbour(RATE_NONE);
    p.max_neighbour_age = 2u * AGE;
    ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
    c.next_step = (uint32_t)K;
    switch (_i) {
    case 0: m.q_est_dot.v[1] = 1.01f * c.accel_gate; break;
    case 1: m.h_ddot.v[2] = -1.01f * c.accel_gate; break;
    default: m.e_q_dot.v[0] = 1.01f * c.accel_gate; break;
    }
    ck_assert_int_eq(fc_controller_law(&c, &s, &m, 1, &u, &t), FC_OK);
    ck_assert_uint_eq(t.step_counts.implausible, 1u);
    ck_assert_uint_eq(t.step_counts.used, 0u);
}
END_TEST

/* The sender's rates: q~' is the DFTE's rate of (16)/(22) at the state it sends, h'' the
 * formation reference's, e_q' = u_ach + d^ - q~' (inside the receivers' gate). */
START_TEST(the_message_carries_the_rates_of_its_step)
{
    fc_controller c;
    fc_controller_params p = canon_params(3);
    fc_sensors s = canon_sensors(0, 3);
    fc_neighbour_msg m, nb[2];
    fc_telemetry t;
    fc_formation_ref ref;
    fc_dfte_state before;
    fc_dfte_rates r;
    fc_vec3 d_hat;
    int i;
    ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
    fc_controller_step(&c, &s, 0, 0, &t);
    s.step = 1;
    nb[0] = canon_message(2, 0);
    nb[1] = canon_message(4, 0);
    before = c.dfte;
    d_hat = c.fteso.d_hat;
    fc_controller_step(&c, &s, nb, 2, &t);
    fc_controller_message(&c, &m);
    ref = fc_formation_at_step(&c.formation, 1u);
    {
        fc_dfte_neighbour dn[2];
        for (i = 0; i < 2; ++i) {
            fc_vec3 lead_p = fc_v3_axpy(nb[i].p_est, p.dt, nb[i].q_est);
            dn[i].p_est = lead_p;
            dn[i].q_est = nb[i].q_est;
            dn[i].h = nb[i].h;
            dn[i].h_dot = nb[i].h_dot;
            dn[i].weight = p.neighbour_weights[i];
        }
        r = fc_dfte_rates_at(&before, &ref, dn, 2);
    }
    for (i = 0; i < 3; ++i) {
        ck_assert_float_eq_tol(m.q_est_dot.v[i], r.q_dot.v[i], 1e-5f * (1.0f + fc_absf(r.q_dot.v[i])));
        ck_assert_float_eq(m.h_ddot.v[i], ref.h_ddot.v[i]);
        ck_assert_float_eq_tol(m.e_q_dot.v[i], t.u_ach.v[i] + d_hat.v[i] - m.q_est_dot.v[i],
                               1e-5f * (1.0f + fc_absf(m.e_q_dot.v[i])));
    }
    ck_assert(fc_absf(m.q_est_dot.v[0]) + fc_absf(m.q_est_dot.v[2]) > 0.0f);
}
END_TEST

Suite *predict_suite(void)
{
    Suite *su = suite_create("predict");
    TCase *tc = tcase_create("d1");
    tcase_add_loop_test(tc, every_field_is_predicted_to_first_order, 0, N_RATE_CASES);
    tcase_add_loop_test(tc, the_motion_of_each_case_matters, 0, N_RATE_CASES);
    tcase_add_loop_test(tc, implausible_rates_are_refused, 0, 3);
    tcase_add_loop_test(tc, the_error_rate_is_followed_over_its_horizon_only, 0, 4);
    tcase_add_test(tc, the_message_carries_the_rates_of_its_step);
    suite_add_tcase(su, tc);
    return su;
}
