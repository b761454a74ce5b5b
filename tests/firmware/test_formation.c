/* formation: h_i(t) of Table 4 and its analytic derivatives. */
#include <math.h>

#include "fc_test.h"

START_TEST(cubic_ring_matches_table4)
{
    fc_formation_params p;
    fc_formation_state st;
    int id;
    for (id = 1; id <= 8; ++id) {
        double t = 37.5, a = 0.02 * t + (2 * id - 1) * M_PI / 4.0;
        fc_formation_ref r;
        canon_cubic_formation(id, &p);
        ck_assert_int_eq(fc_formation_init(&st, &p, 0.01f), FC_OK);
        r = fc_formation_eval(&st, (float)t);
        ck_assert_float_eq_tol(r.h.v[0], (float)(500 * cos(a)), 1e-2f);
        ck_assert_float_eq_tol(r.h.v[1], id <= 4 ? 25.0f : -25.0f, 1e-6f);
        ck_assert_float_eq_tol(r.h.v[2], (float)(500 * sin(a)), 1e-2f);
    }
}
END_TEST

START_TEST(derivatives_match_finite_differences)
{
    fc_formation_params p = {400.0f, 0.02f, 1.3f, 50.0f};
    fc_formation_state st;
    float t = 80.0f, dt = 0.05f;
    int k;
    fc_formation_ref a, b, c;
    ck_assert_int_eq(fc_formation_init(&st, &p, 0.01f), FC_OK);
    a = fc_formation_eval(&st, t - dt);
    b = fc_formation_eval(&st, t);
    c = fc_formation_eval(&st, t + dt);
    for (k = 0; k < 3; ++k) {
        ck_assert_float_eq_tol(b.h_dot.v[k], (c.h.v[k] - a.h.v[k]) / (2 * dt), 2e-2f);
        ck_assert_float_eq_tol(b.h_ddot.v[k], (c.h_dot.v[k] - a.h_dot.v[k]) / (2 * dt), 1e-4f);
    }
}
END_TEST

START_TEST(invalid_fields_are_named)
{
    fc_formation_params p = {-1.0f, 0.02f, 0.0f, 0.0f};
    fc_formation_state st;
    ck_assert_int_eq(fc_formation_init(&st, &p, 0.01f), FC_ERR_FORM_RADIUS);
    p.radius = 1.0f;
    p.rate = NAN;
    ck_assert_int_eq(fc_formation_init(&st, &p, 0.01f), FC_ERR_FORM_RATE);
    p.rate = 0.0f;
    p.phase = INFINITY;
    ck_assert_int_eq(fc_formation_init(&st, &p, 0.01f), FC_ERR_FORM_PHASE);
    p.phase = 0.0f;
    p.height = NAN;
    ck_assert_int_eq(fc_formation_init(&st, &p, 0.01f), FC_ERR_FORM_HEIGHT);
    ck_assert_str_eq(fc_status_field(FC_ERR_FORM_HEIGHT), "formation.height");
}
END_TEST

Suite *formation_suite(void)
{
    Suite *s = suite_create("formation");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, cubic_ring_matches_table4);
    tcase_add_test(tc, derivatives_match_finite_differences);
    tcase_add_test(tc, invalid_fields_are_named);
    suite_add_tcase(s, tc);
    return s;
}
