/* nitsm: surface (25), equivalent control (26) and the back-calculation of SPEC E17. */
#include <math.h>

#include "fc_test.h"

static fc_nitsm_params default_nitsm(void)
{
    fc_controller_params p;
    fc_controller_default_params(&p);
    return p.nitsm;
}

START_TEST(surface_starts_at_zero)
{
    fc_nitsm_params np = default_nitsm();
    fc_nitsm_state st;
    fc_vec3 q0 = fc_v3(20, -1, 3), s;
    ck_assert_int_eq(fc_nitsm_init(&st, &np, q0), FC_OK);
    s = fc_nitsm_surface(&st, q0);
    ck_assert(s.v[0] == 0.0f && s.v[1] == 0.0f && s.v[2] == 0.0f);
}
END_TEST

START_TEST(equivalent_control_is_eq26)
{
    fc_nitsm_params np = default_nitsm();
    fc_nitsm_state st;
    fc_nitsm_neighbour nb[2];
    fc_vec3 u;
    ck_assert_int_eq(fc_nitsm_init(&st, &np, fc_v3_zero()), FC_OK);
    /* target neighbour (e = 0) and one UAV with errors */
    nb[0].e_p = fc_v3_zero();
    nb[0].e_q = fc_v3_zero();
    nb[0].weight = 1.0f;
    nb[1].e_p = fc_v3(1.0f, -2.0f, 0.0f);
    nb[1].e_q = fc_v3(0.0f, 0.5f, 0.0f);
    nb[1].weight = 2.0f;
    u = fc_nitsm_equivalent(&st, fc_v3(4.0f, 0.0f, 1.0f), fc_v3(1.0f, 0.0f, -1.0f), nb, 2,
                            fc_v3(0.1f, 0.2f, 0.3f));
    {
        /* sums: p: 1*(e) + 2*(e - e1); q likewise */
        double sp[3] = {4 + 2 * 3, 0 + 2 * 2, 1 + 2 * 1}, sq[3] = {1 + 2, 0 - 1, -1 - 2};
        double qd[3] = {0.1, 0.2, 0.3};
        int k;
        for (k = 0; k < 3; ++k) {
            double want = -(double)np.l3 * copysign(pow(fabs(sp[k]), (double)np.beta1), sp[k]) -
                          (double)np.l4 * copysign(pow(fabs(sq[k]), (double)np.beta2), sq[k]) + qd[k];
            ck_assert_float_eq_tol(u.v[k], (float)want, 1e-4f);
        }
    }
}
END_TEST

START_TEST(back_calculation_is_an_identity_without_saturation)
{
    fc_nitsm_params a = default_nitsm(), b = default_nitsm();
    fc_nitsm_state sa, sb;
    int k;
    b.integral = FC_NITSM_LITERAL;
    ck_assert_int_eq(fc_nitsm_init(&sa, &a, fc_v3_zero()), FC_OK);
    ck_assert_int_eq(fc_nitsm_init(&sb, &b, fc_v3_zero()), FC_OK);
    for (k = 0; k < 100; ++k) {
        fc_vec3 ueq = fc_v3(sinf((float)k), 1.0f, -0.5f), u = fc_v3(3.0f, 2.0f, 1.0f);
        fc_nitsm_step(&sa, ueq, u, u, 0.01f); /* u_ach = u */
        fc_nitsm_step(&sb, ueq, u, u, 0.01f);
    }
    for (k = 0; k < 3; ++k) {
        ck_assert_float_eq(sa.integral.v[k], sb.integral.v[k]);
    }
    /* with a shortfall, the back-calculated integral absorbs it */
    fc_nitsm_step(&sa, fc_v3_zero(), fc_v3(-10, 0, 0), fc_v3(-1, 0, 0), 0.5f);
    fc_nitsm_step(&sb, fc_v3_zero(), fc_v3(-10, 0, 0), fc_v3(-1, 0, 0), 0.5f);
    ck_assert_float_eq_tol(sa.integral.v[0] - sb.integral.v[0], 4.5f, 1e-5f);
}
END_TEST

START_TEST(invalid_fields_are_named)
{
    fc_nitsm_params np = default_nitsm();
    fc_nitsm_state st;
    np.beta2 = 0.6f;
    ck_assert_int_eq(fc_nitsm_init(&st, &np, fc_v3_zero()), FC_ERR_NITSM_BETA2);
    np = default_nitsm();
    np.beta1 = 1.0f;
    ck_assert_int_eq(fc_nitsm_init(&st, &np, fc_v3_zero()), FC_ERR_NITSM_BETA1);
    np = default_nitsm();
    np.l3 = 0.0f;
    ck_assert_int_eq(fc_nitsm_init(&st, &np, fc_v3_zero()), FC_ERR_NITSM_L3);
    np = default_nitsm();
    np.l4 = -3.0f;
    ck_assert_int_eq(fc_nitsm_init(&st, &np, fc_v3_zero()), FC_ERR_NITSM_L4);
    np = default_nitsm();
    np.integral = (fc_nitsm_integral)5;
    ck_assert_int_eq(fc_nitsm_init(&st, &np, fc_v3_zero()), FC_ERR_NITSM_INTEGRAL);
}
END_TEST

Suite *nitsm_suite(void)
{
    Suite *s = suite_create("nitsm");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, surface_starts_at_zero);
    tcase_add_test(tc, equivalent_control_is_eq26);
    tcase_add_test(tc, back_calculation_is_an_identity_without_saturation);
    tcase_add_test(tc, invalid_fields_are_named);
    suite_add_tcase(s, tc);
    return s;
}
