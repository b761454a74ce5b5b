/* switching: AESTW (27)-(29) with the E21 adaptive law and with (28) as printed; STA, FSTA. */
#include <math.h>

#include "fc_test.h"

static fc_switching_params default_sw(void)
{
    fc_controller_params p;
    fc_controller_default_params(&p);
    return p.switching;
}

typedef struct {
    double worst_late_s;  /* max |s| over the last half */
    double l1_end, l1_max_seen;
    int grew_inside;      /* l1 rose on a step where |s| < delta_s */
    int l2_mismatch;      /* l2 != (29) of l1 */
    double chatter;       /* mean |u_sw(k) - u_sw(k-1)| over the last half */
} sw_run;

/* s' = u_sw + Delta(t), forward Euler at dt (the loop of (32)); with burst, a
 * fault-like fast oscillation 20 sin(3t) m/s^2 on channel 0 during 10-30 s */
static sw_run run_sliding_burst(fc_switching_params p, double t_end, double amp, int persistent,
                                int burst, double *l1_at_30s)
{
    fc_switching_state st;
    sw_run r = {0, 0, 0, 0, 0, 0};
    const float dt = 0.01f;
    float s[3] = {0.5f, -0.3f, 0.0f};
    fc_vec3 prev_u = fc_v3_zero();
    int steps = (int)(t_end / dt), k, j, n_late = 0;
    ck_assert_int_eq(fc_switching_init(&st, &p, dt), FC_OK);
    for (k = 0; k < steps; ++k) {
        double t = k * (double)dt;
        float l1_before[3];
        fc_vec3 u;
        float delta[3];
        delta[0] = (float)(amp * sin(t) + (burst && t >= 10.0 && t < 30.0 ? 20.0 * sin(3.0 * t) : 0.0));
        if (l1_at_30s != 0 && k == (int)(30.0 / dt)) {
            *l1_at_30s = st.l1.v[0];
        }
        delta[1] = (float)(persistent ? amp * 0.5 * cos(0.7 * t) + 0.3 * amp : 0.0);
        delta[2] = 0.0f;
        for (j = 0; j < 3; ++j) {
            l1_before[j] = st.l1.v[j];
        }
        u = fc_switching_step(&st, fc_v3(s[0], s[1], s[2]), dt);
        for (j = 0; j < 3; ++j) {
            float l2_expected = 0.5f * p.sigma1 * p.epsilon * (st.l1.v[j] + p.epsilon) + p.chi;
            if (p.law == FC_SW_AESTW && fabsf(s[j]) < p.delta_s && st.l1.v[j] > l1_before[j]) {
                r.grew_inside = 1;
            }
            if (p.law == FC_SW_AESTW && fabsf(st.l2.v[j] - l2_expected) > 1e-4f * l2_expected) {
                r.l2_mismatch = 1;
            }
            if (st.l1.v[j] > r.l1_max_seen) {
                r.l1_max_seen = st.l1.v[j];
            }
        }
        if (k > steps / 2) {
            for (j = 0; j < 3; ++j) {
                r.worst_late_s = fmax(r.worst_late_s, fabs(s[j]));
            }
            r.chatter += fc_v3_norm(fc_v3_sub(u, prev_u));
            ++n_late;
        }
        prev_u = u;
        for (j = 0; j < 3; ++j) {
            s[j] += dt * (u.v[j] + delta[j]);
        }
    }
    r.l1_end = fmax(fmax(st.l1.v[0], st.l1.v[1]), st.l1.v[2]);
    r.chatter /= n_late;
    return r;
}

static sw_run run_sliding(fc_switching_params p, double t_end, double amp, int persistent)
{
    return run_sliding_burst(p, t_end, amp, persistent, 0, 0);
}

START_TEST(aestw_holds_s_in_a_small_band_with_bounded_gains)
{
    fc_switching_params p = default_sw();
    sw_run r = run_sliding(p, 60.0, 2.0, 1);
    ck_assert_msg(r.worst_late_s < 0.05, "late |s| %.4f", r.worst_late_s);
    ck_assert(!r.grew_inside);          /* l1 grows only while |s| >= delta_s */
    ck_assert(!r.l2_mismatch);          /* l2 follows (29) */
    ck_assert(r.l1_max_seen <= p.l1_max); /* never passes the clamp */
}
END_TEST

START_TEST(e21_gain_leaks_back_inside_the_band)
{
    /* a short push makes l1 grow; once the disturbance is gone, l1 decays to l1(0) */
    fc_switching_params p = default_sw();
    fc_switching_state st;
    float s = 0.0f;
    int k;
    double peak = 0.0;
    const float dt = 0.01f;
    ck_assert_int_eq(fc_switching_init(&st, &p, dt), FC_OK);
    for (k = 0; k < 3000; ++k) {
        float delta = k < 500 ? 40.0f : 0.0f; /* 5 s of a large disturbance */
        fc_vec3 u = fc_switching_step(&st, fc_v3(s, 0, 0), dt);
        s += dt * (u.v[0] + delta);
        peak = fmax(peak, st.l1.v[0]);
    }
    ck_assert(peak > p.l1_init + 1.0);
    ck_assert_msg(st.l1.v[0] < p.l1_init + 0.05f * (float)(peak - p.l1_init),
                  "l1 %.3f did not leak back from %.3f", st.l1.v[0], peak);
}
END_TEST

START_TEST(law28_as_printed_runs_away_at_100hz)
{
    /* SPEC sec 8: with delta_s = 1e-3 at dt = 0.01 s the discrete loop cannot hold
     * |s| inside the band once l1 ~ 25, and (28) never lowers l1 */
    fc_switching_params p = default_sw(), e21 = default_sw();
    sw_run r, re;
    double l1_30 = 0.0, l1e_30 = 0.0;
    p.adaptation = FC_ADAPT_PAPER;
    p.delta_s = 1.0e-3f;
    r = run_sliding_burst(p, 150.0, 2.0, 1, 1, &l1_30);
    /* the burst lifts l1 past ~25; from then on (28) grows at ~1.73 /s without end */
    ck_assert_msg(l1_30 > 25.0, "l1 at 30 s: %.1f", l1_30);
    ck_assert_msg(r.l1_end > l1_30 + 0.8 * 1.73 * 120.0, "l1 %.1f at 30 s, %.1f at 150 s", l1_30,
                  r.l1_end);
    ck_assert(r.l1_end == r.l1_max_seen); /* and never came down */
    /* the E21 law under the same burst: clamped, then back near l1(0) */
    re = run_sliding_burst(e21, 150.0, 2.0, 1, 1, &l1e_30);
    ck_assert(re.l1_max_seen <= e21.l1_max);
    ck_assert_msg(re.l1_end < e21.l1_init + 1.0, "E21 l1 at 150 s: %.2f", re.l1_end);
}
END_TEST

START_TEST(init_refuses_a_clamp_above_the_e21_bound)
{
    fc_switching_params p = default_sw();
    fc_switching_state st;
    float bound = fc_switching_l1_bound(p.delta_s, p.sigma1, 0.01f);
    ck_assert_float_eq_tol(bound, 48.85f, 0.05f); /* ~49 at 100 Hz */
    p.l1_max = bound * 1.01f;
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.01f), FC_ERR_SW_L1_MAX);
    p.l1_max = bound * 0.99f;
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.01f), FC_OK);
    /* a slower loop lowers the bound */
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.02f), FC_ERR_SW_L1_MAX);
}
END_TEST

START_TEST(sta_and_fsta_chatter_more_than_aestw)
{
    fc_switching_params a = default_sw(), sta = default_sw(), fsta = default_sw();
    sw_run ra, rs, rf;
    sta.law = FC_SW_STA;
    fsta.law = FC_SW_FSTA;
    ra = run_sliding(a, 60.0, 2.0, 1);
    rs = run_sliding(sta, 60.0, 2.0, 1);
    rf = run_sliding(fsta, 60.0, 2.0, 1);
    ck_assert(rs.worst_late_s < 0.1 && rf.worst_late_s < 0.1);
    ck_assert_msg(rs.chatter > ra.chatter && rf.chatter > ra.chatter,
                  "chatter aestw %.4g sta %.4g fsta %.4g", ra.chatter, rs.chatter, rf.chatter);
}
END_TEST

START_TEST(invalid_fields_are_named)
{
    fc_switching_state st;
    fc_switching_params p = default_sw();
    p.sigma1 = 0.5f;
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.01f), FC_ERR_SW_SIGMA1);
    p = default_sw();
    p.sigma2 = 0.5f;
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.01f), FC_ERR_SW_SIGMA2);
    p = default_sw();
    p.epsilon = 1.0f; /* must exceed 1/sigma1 = 1.43 */
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.01f), FC_ERR_SW_EPSILON);
    p = default_sw();
    p.delta_s = 0.0f;
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.01f), FC_ERR_SW_DELTA_S);
    p = default_sw();
    p.chi = -1.0f;
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.01f), FC_ERR_SW_CHI);
    p = default_sw();
    p.law = FC_SW_STA;
    p.sta_k[1] = 0.0f;
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.01f), FC_ERR_SW_STA_K2);
    p = default_sw();
    ck_assert_int_eq(fc_switching_init(&st, &p, 0.0f), FC_ERR_DT);
}
END_TEST

Suite *switching_suite(void)
{
    Suite *s = suite_create("switching");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, aestw_holds_s_in_a_small_band_with_bounded_gains);
    tcase_add_test(tc, e21_gain_leaks_back_inside_the_band);
    tcase_add_test(tc, law28_as_printed_runs_away_at_100hz);
    tcase_add_test(tc, init_refuses_a_clamp_above_the_e21_bound);
    tcase_add_test(tc, sta_and_fsta_chatter_more_than_aestw);
    tcase_add_test(tc, invalid_fields_are_named);
    suite_add_tcase(s, tc);
    return s;
}
