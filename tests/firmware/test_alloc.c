/* alloc: the allocation inverts the point-mass model (eqs (2), (4), SPEC E4), saturation,
 * and the anti-windup virtual control u_ach (SPEC E17). */
#include <math.h>

#include "fc_test.h"

static fc_alloc_params default_alloc(void)
{
    fc_controller_params p;
    fc_controller_default_params(&p);
    return p.alloc;
}

/* Draw an in-limit command, compute the acceleration it produces in the double
 * reference model, allocate that acceleration, and compare. */
static void check_inversion(fc_alloc_params ap, int exact, int n, double alpha_lo,
                            double alpha_hi)
{
    fc_alloc_state st;
    unsigned long long rng = 42;
    double worst_acc = 0.0;
    int i, k;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
    for (i = 0; i < n; ++i) {
        double va = test_uniform(&rng, 14, 32), th = test_uniform(&rng, -0.4, 0.4);
        double ps = test_uniform(&rng, -M_PI, M_PI);
        double T = test_uniform(&rng, 0.5, 24.5);
        double al = test_uniform(&rng, alpha_lo, alpha_hi) * M_PI / 180.0;
        double ph = test_uniform(&rng, -58, 58) * M_PI / 180.0;
        double acc[3], back[3];
        fc_alloc_result r;
        ref_accel(&ap, th, ps, va, T, al, ph, exact, acc);
        r = fc_alloc_step(&st, fc_v3((float)acc[0], (float)acc[1], (float)acc[2]), (float)th,
                          (float)ps, (float)va);
        ck_assert_uint_eq(r.saturated, 0u);
        /* the command reproduces the requested acceleration through the model */
        ref_accel(&ap, th, ps, va, r.cmd.thrust, r.cmd.alpha, r.cmd.phi, exact, back);
        for (k = 0; k < 3; ++k) {
            double e = fabs(back[k] - acc[k]);
            worst_acc = e > worst_acc ? e : worst_acc;
            ck_assert_msg(e < 2e-3 + 1e-4 * fabs(acc[k]),
                          "sample %d axis %d: requested %.6f achieved %.6f", i, k, acc[k], back[k]);
        }
        /* and it is the command that produced it (the branch is unique) */
        ck_assert_float_eq_tol(r.cmd.phi, (float)ph, 2e-4f);
        ck_assert_float_eq_tol(r.cmd.alpha, (float)al, 2e-4f);
        ck_assert_float_eq_tol(r.cmd.thrust, (float)T, 5e-3f);
        /* anti-windup is an identity while nothing saturates */
        for (k = 0; k < 3; ++k) {
            ck_assert_float_eq(r.u_ach.v[k], (float)acc[k]);
        }
    }
    ck_assert(worst_acc < 2e-3 + 1e-4 * 30.0);
}

START_TEST(allocation_inverts_the_exact_point_mass_model)
{
    check_inversion(default_alloc(), 1, 2000, -11.5, 11.5);
}
END_TEST

START_TEST(allocation_without_refinement_inverts_the_small_angle_model)
{
    fc_alloc_params ap = default_alloc();
    ap.iterations = 0; /* SPEC E4's closed form, exact for cos a = 1, T sin a = 0 */
    check_inversion(ap, 0, 2000, -11.5, 11.5);
}
END_TEST

START_TEST(dive_requests_use_negative_lift_with_wings_nearly_level)
{
    /* alpha below -CL0/CLa gives negative lift: a push-over, |phi| < 90 deg */
    check_inversion(default_alloc(), 1, 500, -11.5, -1.0);
}
END_TEST

START_TEST(level_wings_level_flight_is_not_singular)
{
    fc_alloc_params ap = default_alloc();
    fc_alloc_state st;
    fc_alloc_result r;
    double back[3];
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
    /* steady level flight: q' = 0 at theta = 0 (eq (13) divides by sin(phi) = 0 here) */
    r = fc_alloc_step(&st, fc_v3(0.0f, 0.0f, 0.0f), 0.0f, 0.3f, 20.0f);
    ck_assert_uint_eq(r.saturated, 0u);
    ck_assert_float_eq(r.cmd.phi, 0.0f);
    ck_assert(r.cmd.alpha > 0.02f && r.cmd.alpha < 0.06f); /* ~2.3 deg, SPEC sec 1 */
    ck_assert(r.cmd.thrust > 0.5f && r.cmd.thrust < 3.0f);
    ref_accel(&ap, 0.0, 0.3, 20.0, r.cmd.thrust, r.cmd.alpha, r.cmd.phi, 1, back);
    ck_assert(fabs(back[0]) < 1e-3 && fabs(back[1]) < 1e-3 && fabs(back[2]) < 1e-3);
}
END_TEST

START_TEST(atan2_turns_a_dive_into_a_pull_up)
{
    /* the literal option documents SPEC E4's failure: a dive request (u_m2 < 0)
     * banks past 90 deg, is clipped to phi_max and the achieved vertical
     * acceleration has the wrong sign */
    fc_alloc_params ap = default_alloc();
    fc_alloc_state st;
    fc_alloc_result r;
    fc_vec3 dive = fc_v3(0.0f, -12.0f, 0.0f); /* 1.2 g down: negative lift needed */
    ap.mode = FC_ALLOC_ATAN2;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
    r = fc_alloc_step(&st, dive, 0.0f, 0.0f, 20.0f);
    ck_assert(fabsf(r.cmd.phi) == ap.phi_max);
    ck_assert(r.u_ach.v[1] > -9.81f); /* the pull-up: far less descent than asked */
    ap.mode = FC_ALLOC_ARCTAN;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
    r = fc_alloc_step(&st, dive, 0.0f, 0.0f, 20.0f);
    ck_assert_float_eq(r.cmd.phi, 0.0f);
    ck_assert(r.cmd.alpha < 0.0f);
    ck_assert(r.u_ach.v[1] < -11.0f);
}
END_TEST

START_TEST(any_input_gives_a_command_inside_the_limits)
{
    fc_alloc_params ap = default_alloc();
    fc_alloc_state st;
    unsigned long long rng = 99;
    const float specials[] = {NAN, INFINITY, -INFINITY, 1e30f, -1e30f, 0.0f, 1e-30f};
    int i, mode;
    for (mode = 0; mode < 3; ++mode) {
        ap.mode = (fc_alloc_mode)mode;
        ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
        for (i = 0; i < 20000; ++i) {
            float in[6];
            int k;
            fc_alloc_result r;
            for (k = 0; k < 6; ++k) {
                double pick = test_uniform(&rng, 0, 1);
                in[k] = pick < 0.15 ? specials[(int)test_uniform(&rng, 0, 7)]
                                    : (float)test_uniform(&rng, -1e4, 1e4) *
                                          (float)pow(10.0, test_uniform(&rng, -4, 0));
            }
            r = fc_alloc_step(&st, fc_v3(in[0], in[1], in[2]), in[3], in[4], in[5]);
            ck_assert(isfinite(r.cmd.thrust) && isfinite(r.cmd.alpha) && isfinite(r.cmd.phi));
            ck_assert(r.cmd.thrust >= ap.thrust_min && r.cmd.thrust <= ap.thrust_max);
            ck_assert(fabsf(r.cmd.alpha) <= ap.alpha_max);
            ck_assert(fabsf(r.cmd.phi) <= ap.phi_max);
            ck_assert(isfinite(r.u_ach.v[0]) && isfinite(r.u_ach.v[1]) && isfinite(r.u_ach.v[2]));
        }
    }
}
END_TEST

START_TEST(saturated_command_reports_what_it_achieves)
{
    fc_alloc_params ap = default_alloc();
    fc_alloc_state st;
    fc_alloc_result r;
    double back[3];
    int k;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
    /* 10 m/s^2 of deceleration along the path: T >= 0 cannot fly it (SPEC sec 8) */
    r = fc_alloc_step(&st, fc_v3(-10.0f, 0.0f, 0.0f), 0.0f, 0.0f, 20.0f);
    ck_assert(r.saturated & FC_SAT_THRUST);
    ck_assert_float_eq(r.cmd.thrust, 0.0f);
    ref_accel(&ap, 0.0, 0.0, 20.0, r.cmd.thrust, r.cmd.alpha, r.cmd.phi, 1, back);
    for (k = 0; k < 3; ++k) {
        ck_assert_float_eq_tol(r.u_ach.v[k], (float)back[k], 1e-3f);
    }
    ck_assert(r.u_ach.v[0] > -2.0f); /* drag alone: far short of -10 */
}
END_TEST

START_TEST(init_rejects_each_invalid_field)
{
    fc_alloc_state st;
    fc_alloc_params ap = default_alloc();
    ap.mass = 0.0f;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_ERR_AL_MASS);
    ap = default_alloc();
    ap.thrust_max = ap.thrust_min;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_ERR_AL_THRUST_MAX);
    ap = default_alloc();
    ap.phi_max = 1.6f;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_ERR_AL_PHI_LIMIT);
    ap = default_alloc();
    ap.alpha_max = -0.1f;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_ERR_AL_ALPHA_LIMIT);
    ap = default_alloc();
    ap.cl_alpha = NAN;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_ERR_AL_CL_ALPHA);
    ap = default_alloc();
    ap.iterations = 9;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_ERR_AL_ITERATIONS);
    ap = default_alloc();
    ap.mode = (fc_alloc_mode)7;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_ERR_AL_MODE);
}
END_TEST

Suite *alloc_suite(void)
{
    Suite *s = suite_create("alloc");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, allocation_inverts_the_exact_point_mass_model);
    tcase_add_test(tc, allocation_without_refinement_inverts_the_small_angle_model);
    tcase_add_test(tc, dive_requests_use_negative_lift_with_wings_nearly_level);
    tcase_add_test(tc, level_wings_level_flight_is_not_singular);
    tcase_add_test(tc, atan2_turns_a_dive_into_a_pull_up);
    tcase_add_test(tc, any_input_gives_a_command_inside_the_limits);
    tcase_add_test(tc, saturated_command_reports_what_it_achieves);
    tcase_add_test(tc, init_rejects_each_invalid_field);
    suite_add_tcase(s, tc);
    return s;
}
