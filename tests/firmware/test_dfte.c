/* dfte: eqs (16)/(22) on a small graph with a moving target; Lemma 1 through the
 * followers' estimators on the canonical topology of SPEC sec 3. */
#include <math.h>
#include <string.h>

#include "fc_test.h"

/* small graph: target 0; leaders 1-2-3 (undirected ring), 1 hears the target;
 * followers 4 (hears 1, 2) and 5 (hears 2, 3), 4-5 undirected */
enum { NL = 3, NF = 2, NU = NL + NF };
static const int hears[NU][4] = {{0, 2, 3, -1}, {1, 3, -1, -1}, {1, 2, -1, -1},
                                 {1, 2, 5, -1}, {2, 3, 4, -1}};

static void target(double t, double p[3], double q[3])
{
    p[0] = 300 * sin(0.02 * t);
    p[1] = 10 + 0.5 * t;
    p[2] = 300 * cos(0.02 * t);
    q[0] = 6 * cos(0.02 * t);
    q[1] = 0.5;
    q[2] = -6 * sin(0.02 * t);
}

typedef struct {
    double worst_leader, worst_follower, chatter;
    double leader_err_at_check; /* max leader error at t_check */
} dfte_run;

static dfte_run run_small_graph(float sigma0, double t_check, double t_end)
{
    fc_dfte_state st[NU];
    fc_formation_state form[NU];
    fc_vec3 prev_q[NU];
    dfte_run res = {0.0, 0.0, 0.0, 0.0};
    const float dt = 0.01f;
    int i, j, k, step, n_chatter = 0;
    for (i = 0; i < NU; ++i) {
        fc_dfte_params dp = {sigma0, 3.5f, 2.5f, i < NL};
        fc_formation_params fp = {i < NL ? 100.0f : 0.0f, i < NL ? 0.02f : 0.0f,
                                  (float)(2 * M_PI * i / 3), 0.0f};
        /* estimators start at the UAVs' scattered positions, velocity 20 m/s along x */
        fc_vec3 p0 = fc_v3(-400.0f + 150.0f * (float)i, 5.0f * (float)i, 900.0f - 90.0f * (float)i);
        ck_assert_int_eq(fc_dfte_init(&st[i], &dp, p0, fc_v3(20, 0, 0)), FC_OK);
        ck_assert_int_eq(fc_formation_init(&form[i], &fp, 0.01f), FC_OK);
        prev_q[i] = st[i].q_est;
    }
    for (step = 0; step * (double)dt <= t_end; ++step) {
        double t = step * (double)dt, tp[3], tq[3];
        fc_dfte_state snap[NU];
        fc_formation_ref ref[NU];
        memcpy(snap, st, sizeof snap);
        target(t, tp, tq);
        for (i = 0; i < NU; ++i) {
            ref[i] = fc_formation_eval(&form[i], (float)t);
        }
        if (t >= t_check - 0.5 * dt) {
            double w[NF][NL], lff[NF * NF] = {3, -1, -1, 3}, rhs[NF * NL] = {1, 1, 0, 0, 1, 1};
            solve_dense(NF, NL, lff, rhs); /* W = -L_ff^-1 L_lf */
            memcpy(w, rhs, sizeof w);
            for (i = 0; i < NL; ++i) {
                double e = 0.0;
                for (k = 0; k < 3; ++k) {
                    double d = snap[i].p_est.v[k] - tp[k] - ref[i].h.v[k];
                    e += d * d;
                }
                res.worst_leader = fmax(res.worst_leader, sqrt(e));
                if (fabs(t - t_check) < 0.5 * dt) {
                    res.leader_err_at_check = fmax(res.leader_err_at_check, sqrt(e));
                }
            }
            for (i = 0; i < NF; ++i) {
                double e = 0.0;
                for (k = 0; k < 3; ++k) {
                    double pc = 0.0;
                    for (j = 0; j < NL; ++j) {
                        pc += w[i][j] * snap[j].p_est.v[k];
                    }
                    e += pow(snap[NL + i].p_est.v[k] - pc, 2);
                }
                res.worst_follower = fmax(res.worst_follower, sqrt(e));
            }
        }
        for (i = 0; i < NU; ++i) {
            fc_dfte_neighbour nb[4];
            int n = 0;
            for (j = 0; hears[i][j] >= 0; ++j) {
                int src = hears[i][j];
                if (src == 0) {
                    nb[n].p_est = fc_v3((float)tp[0], (float)tp[1], (float)tp[2]);
                    nb[n].q_est = fc_v3((float)tq[0], (float)tq[1], (float)tq[2]);
                    nb[n].h = nb[n].h_dot = fc_v3_zero();
                } else {
                    nb[n].p_est = snap[src - 1].p_est;
                    nb[n].q_est = snap[src - 1].q_est;
                    nb[n].h = ref[src - 1].h;
                    nb[n].h_dot = ref[src - 1].h_dot;
                }
                nb[n].weight = 1.0f;
                ++n;
            }
            fc_dfte_step(&st[i], &ref[i], nb, n, dt);
            if (t >= t_check - 0.5 * dt) {
                res.chatter += fc_v3_norm(fc_v3_sub(fc_v3_sub(st[i].q_est, prev_q[i]),
                                                    fc_v3_sub(prev_q[i], snap[i].q_est)));
                ++n_chatter;
            }
            prev_q[i] = st[i].q_est;
        }
    }
    res.chatter /= n_chatter > 0 ? n_chatter : 1;
    return res;
}

START_TEST(leaders_reach_target_plus_offset_and_followers_the_containment_point)
{
    /* finite time: by t = 60 s every estimate is within 0.5 m, and stays there to 120 s */
    dfte_run r = run_small_graph(0.5f, 60.0, 120.0);
    ck_assert_msg(r.worst_leader < 0.5, "leader estimate error %.3f m", r.worst_leader);
    ck_assert_msg(r.worst_follower < 0.5, "follower estimate error %.3f m", r.worst_follower);
}
END_TEST

START_TEST(dfte_converges_faster_and_chatters_less_than_the_sliding_mode_estimator)
{
    /* sigma0 = 0 is the estimator of [40-42] (Remark 4): its position correction
     * is at most m1 = 3.5 m/s, so hundreds of metres take minutes (Fig 13) */
    dfte_run smooth60 = run_small_graph(0.5f, 60.0, 60.0);
    dfte_run smc60 = run_small_graph(0.0f, 60.0, 60.0);
    dfte_run smooth = run_small_graph(0.5f, 350.0, 400.0);
    dfte_run smc = run_small_graph(0.0f, 350.0, 400.0);
    ck_assert(smooth60.leader_err_at_check < 0.5);
    ck_assert_msg(smc60.leader_err_at_check > 20.0, "smc at 60 s: %.2f m", smc60.leader_err_at_check);
    ck_assert_msg(smc.worst_leader < 1.0 && smc.worst_follower < 1.0, "smc late: %.3f / %.3f m",
                  smc.worst_leader, smc.worst_follower);
    ck_assert_msg(smc.chatter > 5.0 * smooth.chatter, "chatter smc %.3g vs dfte %.3g",
                  smc.chatter, smooth.chatter);
}
END_TEST

/* Lemma 1 through the product: the followers' estimators (22), fc_dfte, each hearing the
 * neighbours its controller parameters list (as fc_controller_init accepts them), with
 * the leaders' estimates held at scattered points, settle on W p_l, W = -L_ff^-1 L_lf of
 * that graph, whose rows are non-negative and sum to 1 (the point is in the leaders'
 * hull). Tolerance: the discrete sig^0.5 law keeps a residual of order (kp dt)^2 S per
 * channel (1e-3 m at kp = 3.5, dt = 0.01 s and sums of a few units); 1e-2 m. */
START_TEST(lemma1_the_estimators_settle_on_the_containment_point)
{
    enum { NF = CANON_N - CANON_LEADERS, NL = CANON_LEADERS };
    double w[NF][NL];
    fc_vec3 est_p[CANON_N + 1], est_q[CANON_N + 1];
    fc_dfte_state st[NF];
    fc_controller_params prm[NF];
    unsigned long long rng = 11;
    const float dt = 0.01f;
    int i, j, step;
    canon_containment_weights(w);
    for (i = 0; i < NF; ++i) {
        double sum = 0.0;
        for (j = 0; j < NL; ++j) {
            ck_assert_msg(w[i][j] >= -1e-12, "(-L_ff^-1 L_lf)[%d][%d] = %g < 0", i, j, w[i][j]);
            sum += w[i][j];
        }
        ck_assert_double_eq_tol(sum, 1.0, 1e-12);
    }
    for (i = 1; i <= CANON_N; ++i) {
        est_p[i] = fc_v3((float)test_uniform(&rng, -800, 800), (float)test_uniform(&rng, 0, 100),
                         (float)test_uniform(&rng, -800, 800));
        est_q[i] = i <= NL ? fc_v3_zero() : fc_v3(20.0f, 0.0f, 0.0f);
    }
    for (i = 0; i < NF; ++i) {
        fc_controller c;
        prm[i] = canon_params(NL + 1 + i);
        ck_assert_int_eq(fc_controller_init(&c, &prm[i], est_p[NL + 1 + i], est_q[NL + 1 + i]), FC_OK);
        prm[i] = c.p; /* the topology the product accepted */
        st[i] = c.dfte;
        ck_assert(!st[i].p.use_offsets);
    }
    for (step = 0; step < 6000; ++step) { /* 60 s */
        fc_formation_ref none;
        memset(&none, 0, sizeof none);
        for (i = 0; i < NF; ++i) {
            fc_dfte_sums sums;
            fc_dfte_sums_begin(&st[i], &none, &sums);
            for (j = 0; j < prm[i].n_neighbours; ++j) {
                int id = prm[i].neighbour_ids[j];
                fc_dfte_sums_add(&st[i], &sums, est_p[id], est_q[id], fc_v3_zero(), fc_v3_zero(),
                                 prm[i].neighbour_weights[j]);
            }
            (void)fc_dfte_step_sums(&st[i], &sums, dt);
        }
        for (i = 0; i < NF; ++i) { /* synchronous update: all used the step's values */
            est_p[NL + 1 + i] = st[i].p_est;
            est_q[NL + 1 + i] = st[i].q_est;
        }
    }
    for (i = 0; i < NF; ++i) {
        int k;
        for (k = 0; k < 3; ++k) {
            double want = 0.0;
            for (j = 0; j < NL; ++j) {
                want += w[i][j] * (double)est_p[1 + j].v[k];
            }
            ck_assert_msg(fabs((double)st[i].p_est.v[k] - want) < 1e-2,
                          "follower %d, axis %d: p~ %.4f, containment point %.4f", NL + 1 + i, k,
                          (double)st[i].p_est.v[k], want);
        }
    }
}
END_TEST

START_TEST(invalid_fields_are_named)
{
    fc_dfte_state st;
    fc_dfte_params dp = {1.0f, 3.5f, 2.5f, true};
    ck_assert_int_eq(fc_dfte_init(&st, &dp, fc_v3_zero(), fc_v3_zero()), FC_ERR_DFTE_SIGMA0);
    dp.sigma0 = -0.1f;
    ck_assert_int_eq(fc_dfte_init(&st, &dp, fc_v3_zero(), fc_v3_zero()), FC_ERR_DFTE_SIGMA0);
    dp.sigma0 = 0.5f;
    dp.kp = 0.0f;
    ck_assert_int_eq(fc_dfte_init(&st, &dp, fc_v3_zero(), fc_v3_zero()), FC_ERR_DFTE_KP);
    dp.kp = 1.0f;
    dp.kv = -2.0f;
    ck_assert_int_eq(fc_dfte_init(&st, &dp, fc_v3_zero(), fc_v3_zero()), FC_ERR_DFTE_KV);
    ck_assert_str_eq(fc_status_name(FC_ERR_DFTE_KV), "FC_ERR_DFTE_KV");
}
END_TEST

Suite *dfte_suite(void)
{
    Suite *s = suite_create("dfte");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, leaders_reach_target_plus_offset_and_followers_the_containment_point);
    tcase_add_test(tc, dfte_converges_faster_and_chatters_less_than_the_sliding_mode_estimator);
    tcase_add_test(tc, lemma1_the_estimators_settle_on_the_containment_point);
    tcase_add_test(tc, invalid_fields_are_named);
    suite_add_tcase(s, tc);
    return s;
}
