/* fc_math: sig^a, saturation, the path rotation of eq (12). */
#include <math.h>
#include <stdint.h>
#include <string.h>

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

START_TEST(vector_sig_equals_the_scalar_sig_bit_for_bit)
{
    /* each element of fc_v3_sig is fc_sigf's, bit for bit (0, -0, NaN, inf included) */
    static const float as[] = {0.0f, 0.25f, 0.5f, 0.6f, 0.75f, 1.0f};
    static const float xs[] = {0.0f, -0.0f, 1e-40f, -3e-7f, 0.3f, -2.5f, 7e5f, -3.4e38f, NAN, -INFINITY};
    unsigned i, j;
    for (i = 0; i < sizeof as / sizeof as[0]; ++i) {
        for (j = 0; j + 2 < sizeof xs / sizeof xs[0]; ++j) {
            fc_vec3 v = fc_v3_sig(fc_v3(xs[j], xs[j + 1], xs[j + 2]), as[i]);
            unsigned k;
            for (k = 0; k < 3; ++k) {
                float s = fc_sigf(xs[j + k], as[i]);
                ck_assert_msg(memcmp(&v.v[k], &s, sizeof s) == 0 || (isnan(s) && isnan(v.v[k])),
                              "a = %g, x = %g: %g vs %g", (double)as[i], (double)xs[j + k],
                              (double)v.v[k], (double)s);
            }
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
    ck_assert_float_eq(fc_sigf(-INFINITY, 0.0f), -1.0f);
    ck_assert(isnan(fc_sigf(NAN, 0.0f)) && isnan(fc_sigf(NAN, 0.6f))); /* NaN is not hidden */
}
END_TEST

START_TEST(saturation_clamps_and_passes_nan_to_the_caller)
{
    /* a NaN is not turned into a limit (issue 8: it became the lower bound, a push-over and
     * a hard bank); the caller's finiteness check sees it */
    ck_assert(isnan(fc_satf(NAN, -1.0f, 2.0f)));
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

/* error of got against the double reference ref in ulps of ref's float (denormal ulp 2^-149) */
static double ulp_error(float got, double ref)
{
    int e;
    double ulp;
    frexp(fabs(ref), &e);
    ulp = ldexp(1.0, e - 24);
    if (ulp < ldexp(1.0, -149)) {
        ulp = ldexp(1.0, -149);
    }
    return fabs((double)got - ref) / ulp;
}

/* Every float from 0 through the denormals to FLT_MAX in a stride (plus the edges), so the
 * whole domain, each binade and each of the 16 log2 table intervals is visited. */
#define POW_STRIDE 509u

START_TEST(fast_power_is_within_its_bound_over_the_whole_domain)
{
    /* fc_powabsf(x, a) = |x|^a, a in [0, 1]: <= 1.5 ulp against pow() in double over every
     * x >= 0 (0, denormals, FLT_MAX); the exponents of the module (0.4, 0.6, 0.7, 0.5, 0.75,
     * the FTESO's (kappa + 1)/2), the ends of the domain and a = 0.001 (below 2^-8: the
     * other fixed-point path) */
    static const float as[] = {0.001f, 0.05f, 0.25f, 0.4f, 0.5f, 0.6f, 0.7f, 0.75f, 0.95f, 0.999f};
    static const float edges[] = {0.0f, 1.4e-45f, 1.1754942e-38f, 1.1754944e-38f, 1e-6f, 1.0f,
                                  1e4f, 3.4028235e38f};
    unsigned i, k;
    for (i = 0; i < sizeof as / sizeof as[0]; ++i) {
        double worst = 0.0, worst_x = 0.0;
        uint32_t b;
        for (b = 0; b < 0x7F800000u; b += POW_STRIDE) {
            float x;
            double e;
            memcpy(&x, &b, sizeof x);
            e = ulp_error(fc_powabsf(x, as[i]), pow((double)x, (double)as[i]));
            if (e > worst) {
                worst = e;
                worst_x = x;
            }
        }
        for (k = 0; k < sizeof edges / sizeof edges[0]; ++k) {
            double e = ulp_error(fc_powabsf(edges[k], as[i]), pow((double)edges[k], (double)as[i]));
            ck_assert_msg(e <= 1.5, "a = %g, x = %g: %.3f ulp", (double)as[i], (double)edges[k], e);
            ck_assert(fc_powabsf(-edges[k], as[i]) == fc_powabsf(edges[k], as[i]));
        }
        ck_assert_msg(worst <= 1.5, "a = %g: %.3f ulp at x = %g", (double)as[i], worst, worst_x);
    }
    ck_assert(isnan(fc_powabsf(NAN, 0.6f)));
    ck_assert(isinf(fc_powabsf(INFINITY, 0.6f)));
    ck_assert(fc_powabsf(0.0f, 0.6f) == 0.0f && fc_powabsf(7.0f, 0.0f) == 1.0f);
}
END_TEST

static bool same_float(float a, float b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (isnan(a) && isnan(b));
}

/* ~1000 floats of each binade, each of the 16 log2 table intervals (odd: every mantissa
 * bit varies) */
#define PAIR_STRIDE 8191u

START_TEST(paired_power_equals_two_single_powers_bit_for_bit)
{
    /* fc_sig2f / fc_powabsf2 share the logarithm of x between the two exponents: each
     * result must be exactly fc_sigf's for every x of both signs (0, -0, denormals, FLT_MAX,
     * inf, NaN) and every kind of exponent pair: both general (the switching law's 0.7 and
     * 0.4), one or both on the square-root paths, 1, 0 */
    static const float pairs[][2] = {{0.7f, 0.4f}, {0.4f, 0.7f}, {0.6f, 0.001f}, {0.5f, 0.75f},
                                     {0.7f, 0.5f}, {0.75f, 0.4f}, {1.0f, 0.4f}, {0.0f, 0.7f}};
    static const float specials[] = {0.0f, -0.0f, NAN, INFINITY, -INFINITY, 3.4028235e38f};
    unsigned i, k;
    for (i = 0; i < sizeof pairs / sizeof pairs[0]; ++i) {
        float a = pairs[i][0], b = pairs[i][1];
        uint32_t bits;
        for (bits = 0; bits < 0x7F800000u; bits += PAIR_STRIDE) {
            float x, xa, xb;
            int sign;
            memcpy(&x, &bits, sizeof x);
            for (sign = 0; sign < 2; ++sign, x = -x) {
                fc_sig2f(x, a, b, &xa, &xb);
                ck_assert_msg(same_float(xa, fc_sigf(x, a)) && same_float(xb, fc_sigf(x, b)),
                              "a = %g, b = %g, x = %g", (double)a, (double)b, (double)x);
                fc_powabsf2(x, a, b, &xa, &xb);
                ck_assert(same_float(xa, fc_powabsf(x, a)) && same_float(xb, fc_powabsf(x, b)));
            }
        }
        for (k = 0; k < sizeof specials / sizeof specials[0]; ++k) {
            float xa, xb;
            fc_sig2f(specials[k], a, b, &xa, &xb);
            ck_assert(same_float(xa, fc_sigf(specials[k], a)) &&
                      same_float(xb, fc_sigf(specials[k], b)));
        }
    }
}
END_TEST

START_TEST(own_sin_cos_are_within_their_bound_over_the_whole_range)
{
    /* fc_sincosf against sin/cos in double: |error| <= 1.5 2^-23 for every float x of both
     * signs, up to FLT_MAX (the exact large-argument reduction), and NaN for inf/NaN */
    const double bound = 1.5 * ldexp(1.0, -23);
    double worst = 0.0, worst_x = 0.0;
    uint32_t b;
    int sg;
    float s, c;
    for (b = 0; b < 0x7F800000u; b += POW_STRIDE) {
        for (sg = 0; sg < 2; ++sg) {
            float x;
            double e;
            memcpy(&x, &b, sizeof x);
            x = sg ? -x : x;
            fc_sincosf(x, &s, &c);
            e = fmax(fabs((double)s - sin((double)x)), fabs((double)c - cos((double)x)));
            if (e > worst) {
                worst = e;
                worst_x = x;
            }
        }
    }
    ck_assert_msg(worst <= bound, "%.3g at x = %g", worst, worst_x);
    fc_sincosf(INFINITY, &s, &c);
    ck_assert(isnan(s) && isnan(c));
}
END_TEST

Suite *math_suite(void)
{
    Suite *s = suite_create("math");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, sig_is_odd_and_has_the_right_magnitude);
    tcase_add_test(tc, vector_sig_equals_the_scalar_sig_bit_for_bit);
    tcase_add_test(tc, sig_is_continuous_at_zero);
    tcase_add_test(tc, sig_with_zero_exponent_is_sign);
    tcase_add_test(tc, saturation_clamps_and_passes_nan_to_the_caller);
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, fast_power_is_within_its_bound_over_the_whole_domain);
    tcase_add_test(tc, paired_power_equals_two_single_powers_bit_for_bit);
    tcase_add_test(tc, own_sin_cos_are_within_their_bound_over_the_whole_range);
    tcase_add_test(tc, path_rotation_is_orthonormal_and_first_column_is_velocity_direction);
    suite_add_tcase(s, tc);
    return s;
}
