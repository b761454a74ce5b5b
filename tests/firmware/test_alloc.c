/* alloc: the allocation inverts the point-mass model (eqs (2), (4), SPEC E4), saturation,
 * and the anti-windup virtual control u_ach (SPEC E17). */
#include <float.h>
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
        double qs = 0.5 * ap.rho * va * va * ap.wing_area;
        double normal = (ap.cl0 + ap.cl_alpha * al) * qs + (exact ? T * sin(al) : 0.0);
        fc_alloc_result r;
        if (fabs(normal * cos(ph)) / ap.mass < FC_ALLOC_BANK_RAMP) {
            /* |u_m2| below the bank ramp: the bank is faded on purpose (fc_alloc.h), so the
             * inversion is not exact there; the continuity test covers that region */
            --i;
            continue;
        }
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
        /* the firmware's own forward model (the one the anti-windup uses when a limit
         * is hit) agrees with the double reference on this command */
        {
            fc_vec3 fw = fc_alloc_forward(&st, r.cmd, (float)th, (float)ps, (float)va);
            for (k = 0; k < 3; ++k) {
                ck_assert_msg(fabs(fw.v[k] - back[k]) < 1e-4 + 1e-5 * fabs(back[k]),
                              "sample %d axis %d: forward %.6f reference %.6f", i, k, fw.v[k],
                              back[k]);
            }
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
    /* with a lateral part beyond the bank ramp the literal bank is clipped at phi_max */
    r = fc_alloc_step(&st, fc_v3(0.0f, -12.0f, 2.0f), 0.0f, 0.0f, 20.0f);
    ck_assert(r.cmd.phi == ap.phi_max);
    ck_assert(r.u_ach.v[1] > -9.81f);
    r = fc_alloc_step(&st, dive, 0.0f, 0.0f, 20.0f);
    ck_assert_float_eq(r.cmd.phi, 0.0f); /* straight behind: the continuous choice, level */
    ck_assert(r.u_ach.v[1] > -9.81f); /* the pull-up: far less descent than asked */
    ap.mode = FC_ALLOC_ARCTAN;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
    r = fc_alloc_step(&st, dive, 0.0f, 0.0f, 20.0f);
    ck_assert_float_eq(r.cmd.phi, 0.0f);
    ck_assert(r.cmd.alpha < 0.0f);
    ck_assert(r.u_ach.v[1] < -11.0f);
}
END_TEST

/* u in the earth frame that makes the path-frame demand u_m at (theta, psi) */
static fc_vec3 earth_of_path(const fc_alloc_params *ap, double th, double ps, const double um[3])
{
    double ct = cos(th), st = sin(th), cp = cos(ps), sp = sin(ps);
    return fc_v3((float)(ct * cp * um[0] - st * cp * um[1] + sp * um[2]),
                 (float)(st * um[0] + ct * um[1] - ap->gravity),
                 (float)(-ct * sp * um[0] + st * sp * um[1] + cp * um[2]));
}

START_TEST(limits_are_reached_in_the_direction_of_the_request)
{
    /* a request beyond a limit drives that actuator to the limit on the side of the
     * request, and leaves the others where the request puts them */
    fc_alloc_params ap = default_alloc();
    fc_alloc_state st;
    const double th = 0.1, ps = 0.4, va = 20.0, g = 9.81;
    int mode;
    for (mode = 0; mode < 3; ++mode) {
        const double fast[3] = {40.0, g, 0.0}, slow[3] = {-40.0, g, 0.0};
        const double climb[3] = {0.0, 80.0, 0.0}, dive[3] = {0.0, -60.0, 0.0};
        const double right[3] = {0.0, g, 40.0}, left[3] = {0.0, g, -40.0};
        fc_alloc_result r;
        ap = default_alloc();
        ap.mode = (fc_alloc_mode)mode;
        ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
        r = fc_alloc_step(&st, earth_of_path(&ap, th, ps, fast), (float)th, (float)ps, (float)va);
        ck_assert(r.cmd.thrust == ap.thrust_max && (r.saturated & FC_SAT_THRUST));
        r = fc_alloc_step(&st, earth_of_path(&ap, th, ps, slow), (float)th, (float)ps, (float)va);
        ck_assert(r.cmd.thrust == ap.thrust_min && (r.saturated & FC_SAT_THRUST));
        r = fc_alloc_step(&st, earth_of_path(&ap, th, ps, climb), (float)th, (float)ps, (float)va);
        ck_assert(r.cmd.alpha == ap.alpha_max && (r.saturated & FC_SAT_ALPHA));
        ck_assert(fabsf(r.cmd.phi) < 1e-5f);
        r = fc_alloc_step(&st, earth_of_path(&ap, th, ps, right), (float)th, (float)ps, (float)va);
        ck_assert(r.cmd.phi == ap.phi_max && (r.saturated & FC_SAT_PHI));
        ck_assert(r.u_ach.v[0] * (float)sin(ps) + r.u_ach.v[2] * (float)cos(ps) > 5.0f);
        r = fc_alloc_step(&st, earth_of_path(&ap, th, ps, left), (float)th, (float)ps, (float)va);
        ck_assert(r.cmd.phi == -ap.phi_max && (r.saturated & FC_SAT_PHI));
        ck_assert(r.u_ach.v[0] * (float)sin(ps) + r.u_ach.v[2] * (float)cos(ps) < -5.0f);
        r = fc_alloc_step(&st, earth_of_path(&ap, th, ps, dive), (float)th, (float)ps, (float)va);
        if (ap.mode == FC_ALLOC_ATAN2) {
            ck_assert(r.cmd.alpha == ap.alpha_max); /* the literal pull-up (SPEC E20) */
        } else {
            ck_assert(r.cmd.alpha == -ap.alpha_max && (r.saturated & FC_SAT_ALPHA));
        }
        ck_assert(fabsf(r.cmd.phi) < 1e-5f);
    }
}
END_TEST

/* Continuity of the bank command (fc_alloc.h): phi = clip(phi*) w with the ramp w of
 * width FC_ALLOC_BANK_RAMP has |grad phi| <= (1 + phi_max)/RAMP in ARCTAN and EQ13 and
 * sqrt(2) (1 + phi_max)/RAMP in ATAN2 (its ramp weight has two terms), so between two
 * requests |dphi| <= L |du_m| = L |du| (R is orthonormal). The float evaluation adds the
 * rounding of u_m = R^T (u + g) (4 roundings of magnitude <= |u| + g per component, two
 * samples) through L, and a few ulp of phi_max for phi itself. */
static double bank_lipschitz(const fc_alloc_params *ap)
{
    double l = (1.0 + ap->phi_max) / FC_ALLOC_BANK_RAMP;
    return ap->mode == FC_ALLOC_ATAN2 ? sqrt(2.0) * l : l;
}

static double sweep_segment(fc_alloc_params ap, double th, double ps, const double a[3],
                            const double b[3], int n)
{
    fc_alloc_state st;
    double worst = 0.0, lip = bank_lipschitz(&ap);
    float prev_phi = 0.0f;
    fc_vec3 prev_u = fc_v3_zero();
    int i, k;
    ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
    for (i = 0; i <= n; ++i) {
        double um[3], du = 0.0, umax = 0.0, tol;
        fc_vec3 u;
        fc_alloc_result r;
        for (k = 0; k < 3; ++k) {
            um[k] = a[k] + (b[k] - a[k]) * i / n;
        }
        u = earth_of_path(&ap, th, ps, um);
        r = fc_alloc_step(&st, u, (float)th, (float)ps, 20.0f);
        ck_assert_uint_eq(r.saturated & FC_SAT_INVALID, 0u);
        if (i > 0) {
            for (k = 0; k < 3; ++k) {
                double d = (double)u.v[k] - (double)prev_u.v[k];
                du += d * d;
                umax = fmax(umax, fabs((double)u.v[k]));
            }
            du = sqrt(du);
            tol = lip * 8.0 * FLT_EPSILON * (umax + ap.gravity) + 8.0 * FLT_EPSILON;
            ck_assert_msg(fabs((double)r.cmd.phi - prev_phi) <= lip * du + tol,
                          "mode %d, u_m = (%g, %g, %g): phi %.6f -> %.6f for |du| = %.3g "
                          "(bound %.3g rad)", (int)ap.mode, um[0], um[1], um[2], prev_phi,
                          r.cmd.phi, du, lip * du + tol);
            worst = fmax(worst, fabs((double)r.cmd.phi - prev_phi));
        }
        prev_phi = r.cmd.phi;
        prev_u = u;
    }
    return worst;
}

START_TEST(bank_is_continuous_through_every_branch_boundary)
{
    /* u_m = (u1, u2, u3): through zero g (u2 = 0, the arctan singularity: the case of
     * issue 8 is u = (0, -g +- 0.001, +-0.01) at theta = psi = 0), the clip boundaries
     * |phi*| = phi_max, the dive axis (u2 < 0, u3 = 0: atan2's branch cut), the origin
     * and eq (13)'s |sin phi| = 1e-6 switch, at two attitudes, in all three modes */
    static const double seg[][2][3] = {
        {{0.5, -0.001, 0.01}, {0.5, 0.001, 0.01}},
        {{0.5, -0.001, -0.01}, {0.5, 0.001, -0.01}},
        {{0.5, -2.0, 5.0}, {0.5, 2.0, 5.0}},
        {{0.5, -2.0, -5.0}, {0.5, 2.0, -5.0}},
        {{0.5, -0.5, -0.15}, {0.5, 0.5, 0.15}},
        {{0.5, -5.0, -1.0}, {0.5, -5.0, 1.0}},
        {{0.5, 9.81, -1e-4}, {0.5, 9.81, 1e-4}},
        {{0.5, 9.81, 30.0}, {0.5, -9.81, 30.0}},
        {{0.5, 3.0, -10.0}, {0.5, 3.0, 10.0}},
    };
    static const double att[][2] = {{0.0, 0.0}, {0.2, -0.7}};
    fc_alloc_params ap = default_alloc();
    unsigned s, a;
    int mode, j;
    for (mode = 0; mode < 3; ++mode) {
        ap.mode = (fc_alloc_mode)mode;
        for (a = 0; a < 2; ++a) {
            for (s = 0; s < sizeof seg / sizeof seg[0]; ++s) {
                sweep_segment(ap, att[a][0], att[a][1], seg[s][0], seg[s][1], 400);
            }
            /* circles of radius 3 and 0.3 m/s^2 around zero g: every boundary in bank angle */
            for (j = 0; j < 360; ++j) {
                double b0 = -M_PI + 2.0 * M_PI * j / 360, b1 = -M_PI + 2.0 * M_PI * (j + 1) / 360;
                double r3a[3] = {0.5, 3.0 * cos(b0), 3.0 * sin(b0)};
                double r3b[3] = {0.5, 3.0 * cos(b1), 3.0 * sin(b1)};
                double r0a[3] = {0.5, 0.3 * cos(b0), 0.3 * sin(b0)};
                double r0b[3] = {0.5, 0.3 * cos(b1), 0.3 * sin(b1)};
                sweep_segment(ap, att[a][0], att[a][1], r3a, r3b, 4);
                sweep_segment(ap, att[a][0], att[a][1], r0a, r0b, 4);
            }
        }
    }
}
END_TEST

START_TEST(overflowing_request_gives_the_safe_command_with_a_flag)
{
    /* finite inputs whose intermediates overflow (issue 8: u = (3e38, 3e38, 3e38) gave
     * alpha = -alpha_max): the last valid command, else trim, flagged, never a limit */
    static const float huge[][3] = {
        {3e38f, 3e38f, 3e38f}, {-3e38f, 3e38f, -3e38f}, {3e38f, 0.0f, 0.0f}, {0.0f, 3e38f, 3e38f}};
    fc_alloc_params ap = default_alloc();
    fc_alloc_state st;
    int mode;
    unsigned i;
    for (mode = 0; mode < 3; ++mode) {
        fc_alloc_result trim, valid, r;
        ap.mode = (fc_alloc_mode)mode;
        for (i = 0; i < sizeof huge / sizeof huge[0]; ++i) {
            fc_vec3 u = fc_v3(huge[i][0], huge[i][1], huge[i][2]);
            ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
            trim = fc_alloc_hold(&st);
            r = fc_alloc_step(&st, u, 0.0f, 0.0f, 20.0f);
            ck_assert_msg(r.saturated & FC_SAT_INVALID, "mode %d input %u: flags %#x", mode, i,
                          r.saturated);
            ck_assert(r.saturated & FC_SAT_OVERFLOW);
            ck_assert(r.cmd.thrust == trim.cmd.thrust && r.cmd.alpha == trim.cmd.alpha &&
                      r.cmd.phi == trim.cmd.phi);
            valid = fc_alloc_step(&st, fc_v3(0.3f, 0.5f, 0.8f), 0.05f, 0.2f, 20.0f);
            ck_assert_uint_eq(valid.saturated, 0u);
            r = fc_alloc_step(&st, u, 0.05f, 0.2f, 20.0f);
            ck_assert(r.saturated & FC_SAT_INVALID);
            ck_assert(r.cmd.thrust == valid.cmd.thrust && r.cmd.alpha == valid.cmd.alpha &&
                      r.cmd.phi == valid.cmd.phi);
            ck_assert(isfinite(r.u_ach.v[0]) && isfinite(r.u_ach.v[1]) && isfinite(r.u_ach.v[2]));
        }
    }
}
END_TEST

START_TEST(thrust_is_computed_at_the_clipped_angle_of_attack)
{
    /* a pull-up beyond alpha_max with a deceleration: the thrust must balance the drag at
     * the alpha the aircraft flies (alpha_max), not at the raw alpha (issue 8, item 3) */
    fc_alloc_params ap = default_alloc();
    fc_alloc_state st;
    const double va = 20.0, qs = 0.5 * ap.rho * va * va * ap.wing_area;
    const double k = ap.chord / (M_PI * ap.span), a_c = ap.alpha_max;
    const double cl = ap.cl0 + ap.cl_alpha * a_c, drag_c = (ap.cd0 + k * cl * cl) * qs;
    const double wanted = 5.0; /* N of thrust left after the drag at alpha_max */
    int exact;
    for (exact = 0; exact < 2; ++exact) {
        double um[3], expect;
        fc_alloc_result r;
        ap = default_alloc();
        ap.iterations = exact ? 3 : 0;
        ck_assert_int_eq(fc_alloc_init(&st, &ap), FC_OK);
        /* m u_m1 + D(alpha_max) = wanted (times cos a in the exact model); u_m2: 6 g */
        um[0] = (wanted * (exact ? cos(a_c) : 1.0) - drag_c) / ap.mass;
        um[1] = 6.0 * ap.gravity;
        um[2] = 0.0;
        expect = (ap.mass * um[0] + drag_c) / (exact ? cos(a_c) : 1.0);
        r = fc_alloc_step(&st, earth_of_path(&ap, 0.0, 0.0, um), 0.0f, 0.0f, (float)va);
        ck_assert(r.cmd.alpha == ap.alpha_max && (r.saturated & FC_SAT_ALPHA));
        ck_assert(r.unsat.alpha > ap.alpha_max);
        ck_assert_msg(fabs(r.cmd.thrust - expect) < 1e-3, "exact %d: thrust %.4f, expected %.4f",
                      exact, r.cmd.thrust, expect);
        ck_assert(!(r.saturated & FC_SAT_THRUST));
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
    tcase_add_test(tc, limits_are_reached_in_the_direction_of_the_request);
    tcase_add_test(tc, bank_is_continuous_through_every_branch_boundary);
    tcase_add_test(tc, overflowing_request_gives_the_safe_command_with_a_flag);
    tcase_add_test(tc, thrust_is_computed_at_the_clipped_angle_of_attack);
    tcase_add_test(tc, saturated_command_reports_what_it_achieves);
    tcase_add_test(tc, init_rejects_each_invalid_field);
    suite_add_tcase(s, tc);
    return s;
}
