/* fc_math: sig^a, saturation, the path rotation of eq (12). */
#include <math.h>

#include "fc_test.h"

START_TEST(sig_is_odd_and_has_the_right_magnitude)
{
    const float as[] = {0.25f, 0.5f, 0.6f, 0.75f, 0.95f};
    const float xs[] = {1e-6f, 0.01f, 0.3f, 1.0f, 2.5f, 700.0f};
    unsigned i, j;
    for (i = 0; i < sizeof as / sizeof as[0]; ++i) {
        for (j = 0; j < sizeof xs / sizeof xs[0]; ++j) {
            float a = as[i], x = xs[j];
            float pos = fc_sigf(x, a), neg = fc_sigf(-x, a);
            ck_assert_float_eq(neg, -pos);                            /* odd */
            ck_assert_float_eq_tol(pos, powf(x, a), 1e-6f * (1.0f + pos)); /* |x|^a */
            ck_assert(pos > 0.0f);
        }
    }
}
END_TEST

START_TEST(sig_is_continuous_at_zero)
{
    /* for a > 0: sig(x) -> 0 as x -> 0, and sig(0) = 0 */
    ck_assert_float_eq(fc_sigf(0.0f, 0.5f), 0.0f);
    ck_assert(fabsf(fc_sigf(1e-12f, 0.5f)) < 1e-5f);
    ck_assert(fabsf(fc_sigf(-1e-12f, 0.5f)) < 1e-5f);
    ck_assert(fabsf(fc_sigf(1e-20f, 0.25f)) < 1e-4f);
}
END_TEST

START_TEST(sig_with_zero_exponent_is_sign)
{
    ck_assert_float_eq(fc_sigf(3.0f, 0.0f), 1.0f);
    ck_assert_float_eq(fc_sigf(1e-30f, 0.0f), 1.0f);
    ck_assert_float_eq(fc_sigf(-2.0f, 0.0f), -1.0f);
    ck_assert_float_eq(fc_sigf(0.0f, 0.0f), 0.0f);
    ck_assert_float_eq(fc_sigf(-5.0f, 1.0f), -5.0f);
}
END_TEST

START_TEST(saturation_never_lets_nan_or_inf_out)
{
    ck_assert_float_eq(fc_satf(NAN, -1.0f, 2.0f), -1.0f);
    ck_assert_float_eq(fc_satf(INFINITY, -1.0f, 2.0f), 2.0f);
    ck_assert_float_eq(fc_satf(-INFINITY, -1.0f, 2.0f), -1.0f);
    ck_assert_float_eq(fc_satf(0.5f, -1.0f, 2.0f), 0.5f);
    ck_assert(!fc_isfinite(NAN) && !fc_isfinite(INFINITY) && fc_isfinite(1e38f));
}
END_TEST

START_TEST(path_rotation_is_orthonormal_and_first_column_is_velocity_direction)
{
    unsigned long long rng = 7;
    int n, i, j, k;
    for (n = 0; n < 200; ++n) {
        float th = (float)test_uniform(&rng, -1.5, 1.5), ps = (float)test_uniform(&rng, -7, 7);
        fc_mat3 r = fc_path_rotation(th, ps);
        for (i = 0; i < 3; ++i) {
            for (j = 0; j < 3; ++j) {
                float d = 0.0f;
                for (k = 0; k < 3; ++k) {
                    d += r.m[k][i] * r.m[k][j];
                }
                ck_assert_float_eq_tol(d, i == j ? 1.0f : 0.0f, 1e-5f);
            }
        }
        /* eq (1): q / V = [cos th cos ps, sin th, -cos th sin ps] */
        ck_assert_float_eq_tol(r.m[0][0], cosf(th) * cosf(ps), 1e-6f);
        ck_assert_float_eq_tol(r.m[1][0], sinf(th), 1e-6f);
        ck_assert_float_eq_tol(r.m[2][0], -cosf(th) * sinf(ps), 1e-6f);
    }
}
END_TEST

Suite *math_suite(void)
{
    Suite *s = suite_create("math");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, sig_is_odd_and_has_the_right_magnitude);
    tcase_add_test(tc, sig_is_continuous_at_zero);
    tcase_add_test(tc, sig_with_zero_exponent_is_sign);
    tcase_add_test(tc, saturation_never_lets_nan_or_inf_out);
    tcase_add_test(tc, path_rotation_is_orthonormal_and_first_column_is_velocity_direction);
    suite_add_tcase(s, tc);
    return s;
}
