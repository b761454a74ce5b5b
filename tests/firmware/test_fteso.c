/* fteso: eq (24) reconstructs a known disturbance acting on a double integrator. */
#include <math.h>

#include "fc_test.h"

static fc_fteso_params paper_fteso(void)
{
    fc_controller_params p;
    fc_controller_default_params(&p);
    return p.fteso;
}

static void disturbance(double t, double d[3])
{
    d[0] = 1.5 * sin(0.5 * t);
    d[1] = -0.8 + 0.6 * cos(0.3 * t);
    d[2] = 0.15 * 9.81 * sin(0.1 * M_PI * t);
}

START_TEST(observer_converges_to_a_smooth_disturbance)
{
    /* truth: p' = q, q' = u + d(t), integrated finely (RK4, 10 sub-steps);
     * observer at dt = 0.01 s, fed the exact u */
    fc_fteso_params fp = paper_fteso();
    fc_fteso_state st;
    double p[3] = {10, 50, -20}, q[3] = {20, 0, 0}, t = 0.0, worst_late = 0.0;
    const double dt = 0.01;
    int step, k, sub;
    ck_assert_int_eq(fc_fteso_init(&st, &fp, fc_v3(10, 50, -20), fc_v3(20, 0, 0)), FC_OK);
    for (step = 0; step < 3000; ++step) {
        double u[3], d[3];
        for (k = 0; k < 3; ++k) {
            u[k] = -0.2 * p[k] * 0.01 - 0.5 * (q[k] - (k == 0 ? 20 : 0)) + sin(0.2 * t + k);
        }
        disturbance(t, d);
        if (t >= 5.0) {
            for (k = 0; k < 3; ++k) {
                double e = fabs(st.d_hat.v[k] - d[k]);
                worst_late = e > worst_late ? e : worst_late;
            }
        }
        fc_fteso_step(&st, fc_v3((float)p[0], (float)p[1], (float)p[2]),
                      fc_v3((float)u[0], (float)u[1], (float)u[2]), (float)dt);
        for (sub = 0; sub < 10; ++sub) { /* exact enough: midpoint of d, u held */
            double h = dt / 10, dm[3];
            disturbance(t + 0.5 * h, dm);
            for (k = 0; k < 3; ++k) {
                double a = u[k] + dm[k];
                p[k] += h * q[k] + 0.5 * h * h * a;
                q[k] += h * a;
            }
            t += h;
        }
    }
    /* after 5 s, |d^ - d| < 0.1 m/s^2 on every axis (|d| up to 1.5 m/s^2) */
    ck_assert_msg(worst_late < 0.1, "worst |d^ - d| after 5 s: %.4f", worst_late);
}
END_TEST

START_TEST(observer_without_disturbance_stays_at_zero)
{
    fc_fteso_params fp = paper_fteso();
    fc_fteso_state st;
    int i;
    fc_vec3 p = fc_v3(0, 0, 0), q = fc_v3(1, 2, 3);
    ck_assert_int_eq(fc_fteso_init(&st, &fp, p, q), FC_OK);
    for (i = 0; i < 1000; ++i) {
        /* uniform motion under u = 0, integrated as the observer integrates it */
        fc_fteso_step(&st, p, fc_v3_zero(), 0.01f);
        p = fc_v3_axpy(p, 0.01f, q);
    }
    ck_assert(st.d_hat.v[0] == 0.0f && st.d_hat.v[1] == 0.0f && st.d_hat.v[2] == 0.0f);
    ck_assert(fc_v3_norm(fc_v3_sub(st.p_hat, p)) < 1e-5f);
}
END_TEST

START_TEST(invalid_fields_are_named)
{
    fc_fteso_params fp = paper_fteso();
    fc_fteso_state st;
    fp.kappa = 1.0f;
    ck_assert_int_eq(fc_fteso_init(&st, &fp, fc_v3_zero(), fc_v3_zero()), FC_ERR_FTESO_KAPPA);
    fp = paper_fteso();
    fp.k2 = 0.0f;
    ck_assert_int_eq(fc_fteso_init(&st, &fp, fc_v3_zero(), fc_v3_zero()), FC_ERR_FTESO_K2);
    fp = paper_fteso();
    fp.k3 = NAN;
    ck_assert_int_eq(fc_fteso_init(&st, &fp, fc_v3_zero(), fc_v3_zero()), FC_ERR_FTESO_K3);
    fp = paper_fteso();
    ck_assert_int_eq(fc_fteso_init(&st, &fp, fc_v3(NAN, 0, 0), fc_v3_zero()),
                     FC_ERR_INITIAL_STATE);
}
END_TEST

Suite *fteso_suite(void)
{
    Suite *s = suite_create("fteso");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, observer_converges_to_a_smooth_disturbance);
    tcase_add_test(tc, observer_without_disturbance_stays_at_zero);
    tcase_add_test(tc, invalid_fields_are_named);
    suite_add_tcase(s, tc);
    return s;
}
