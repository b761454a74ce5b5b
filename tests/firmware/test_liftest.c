/* liftest (X1): the lift-coefficient offset estimate, alone (the derived first-order
 * response) and in the controller flying the airframe with an angle-of-attack bias. */
#include <math.h>

#include "fc_test.h"

static fc_liftest_params default_liftest(void)
{
    fc_controller_params p;
    fc_controller_default_params(&p);
    return p.liftest;
}

/* The lift sensitivity s = (qS/m) n of the default airframe at airspeed v, unit n. */
static fc_vec3 sensitivity_at(double v, fc_vec3 n)
{
    fc_controller_params p;
    double qs_m;
    fc_controller_default_params(&p);
    qs_m = 0.5 * p.alloc.rho * v * v * p.alloc.wing_area / p.alloc.mass;
    return fc_v3_scale(n, (float)qs_m);
}

/* d^ = (c - c^) s exactly (the FTESO converged on a model whose only error is the lift
 * offset c): c^ follows c - c^(t) = c (1 - gamma dt)^k, whatever the airspeed does, so
 * after k steps |c - c^| <= |c| (1 - gamma dt)^k (+ float rounding, 1e-5 relative). */
START_TEST(offset_follows_the_derived_first_order_response_at_any_airspeed)
{
    fc_liftest_params lp = default_liftest();
    fc_liftest_state a, b;
    const double c = 22.918 * 2.0 * M_PI / 180.0; /* a 2 deg alpha bias: 0.8 */
    const float dt = 0.01f;
    fc_vec3 n = fc_v3(0.0f, 0.8f, 0.6f);
    /* six time constants 1/gamma of the default gamma */
    const int steps = (int)ceil(6.0 / ((double)lp.rate * (double)dt));
    int k;
    ck_assert_int_eq(fc_liftest_init(&a, &lp), FC_OK);
    ck_assert_int_eq(fc_liftest_init(&b, &lp), FC_OK);
    ck_assert(steps > 0 && steps <= 1000000);
    for (k = 1; k <= steps; ++k) {
        /* a: the airspeed sweeps 15 .. 45 m/s (q S by 9x); b: held at 30 m/s */
        double v = 30.0 + 15.0 * sin(0.05 * k * dt);
        fc_vec3 sa = sensitivity_at(v, n), sb = sensitivity_at(30.0, n);
        double bound;
        fc_liftest_step(&a, &lp, fc_v3_scale(sa, (float)(c - a.offset)), sa, dt);
        fc_liftest_step(&b, &lp, fc_v3_scale(sb, (float)(c - b.offset)), sb, dt);
        bound = c * pow(1.0 - lp.rate * dt, k) + 1e-5 * c;
        ck_assert_msg(fabs(c - a.offset) <= bound, "step %d: |c - c^| = %g > %g", k,
                      fabs(c - a.offset), bound);
        /* the response does not depend on the airspeed (the q S of s cancels) */
        ck_assert_msg(fabs(a.offset - b.offset) <= 1e-5 * c, "step %d: %g vs %g", k, a.offset,
                      b.offset);
    }
    /* 6 time constants: within (1 - gamma dt)^steps <= e^-6 = 0.25 % of c */
    ck_assert(fabs(c - a.offset) <= 0.0025 * c);
}
END_TEST

START_TEST(offset_and_its_rate_stay_inside_their_bounds)
{
    fc_liftest_params lp = default_liftest();
    fc_liftest_state st;
    const float dt = 0.01f;
    fc_vec3 s = sensitivity_at(5.0, fc_v3(0.0f, 1.0f, 0.0f)); /* low airspeed: small s */
    float last;
    int k;
    ck_assert_int_eq(fc_liftest_init(&st, &lp), FC_OK);
    last = st.offset;
    for (k = 0; k < 5000; ++k) {
        /* a huge residual (1000 m/s^2) along s, then against it */
        fc_vec3 d = fc_v3_scale(s, k < 2500 ? 1.0e3f : -1.0e3f);
        fc_liftest_step(&st, &lp, d, s, dt);
        ck_assert(fabsf(st.offset) <= lp.max_offset);
        /* |c^'| <= gamma c_max (rounding of one addition allowed) */
        ck_assert(fabsf(st.offset - last) <= lp.rate * lp.max_offset * dt * (1.0f + 1e-5f));
        last = st.offset;
    }
    ck_assert(st.offset == -lp.max_offset); /* reached the bound and held it */
}
END_TEST

START_TEST(no_update_without_sensitivity_finite_input_or_enable)
{
    fc_liftest_params lp = default_liftest();
    fc_liftest_state st;
    const float nan = (float)NAN;
    fc_vec3 s = sensitivity_at(30.0, fc_v3(0.0f, 1.0f, 0.0f));
    ck_assert_int_eq(fc_liftest_init(&st, &lp), FC_OK);
    fc_liftest_step(&st, &lp, s, s, 0.01f);
    ck_assert(st.offset > 0.0f);
    st.offset = 0.25f;
    fc_liftest_step(&st, &lp, s, fc_v3_zero(), 0.01f); /* the allocation held: s = 0 */
    fc_liftest_step(&st, &lp, fc_v3(nan, 0.0f, 0.0f), s, 0.01f);
    fc_liftest_step(&st, &lp, s, fc_v3(0.0f, nan, 0.0f), 0.01f);
    fc_liftest_step(&st, &lp, s, fc_v3(0.0f, 1.0e30f, 0.0f), 0.01f); /* s . s overflows */
    ck_assert(st.offset == 0.25f);
    fc_liftest_reset(&st);
    ck_assert(st.offset == 0.0f);
    lp.enabled = false;
    ck_assert_int_eq(fc_liftest_init(&st, &lp), FC_OK);
    fc_liftest_step(&st, &lp, s, s, 0.01f);
    ck_assert(st.offset == 0.0f);
}
END_TEST

START_TEST(invalid_fields_are_named)
{
    fc_liftest_params good = default_liftest(), p;
    fc_liftest_state st;
    const float bad_rate[] = {0.0f, -1.0f, 10.5f, (float)NAN, (float)INFINITY};
    const float bad_max[] = {0.0f, -0.5f, 11.0f, (float)NAN};
    unsigned i;
    ck_assert_int_eq(fc_liftest_init(0, &good), FC_ERR_NULL);
    ck_assert_int_eq(fc_liftest_init(&st, 0), FC_ERR_NULL);
    for (i = 0; i < sizeof bad_rate / sizeof bad_rate[0]; ++i) {
        p = good;
        p.rate = bad_rate[i];
        ck_assert_int_eq(fc_liftest_init(&st, &p), FC_ERR_LIFTEST_RATE);
        ck_assert_str_eq(fc_status_field(FC_ERR_LIFTEST_RATE), "liftest.rate");
    }
    for (i = 0; i < sizeof bad_max / sizeof bad_max[0]; ++i) {
        p = good;
        p.max_offset = bad_max[i];
        ck_assert_int_eq(fc_liftest_init(&st, &p), FC_ERR_LIFTEST_MAX_OFFSET);
    }
}
END_TEST

START_TEST(presets_default_on_literal_off)
{
    fc_controller_params d, l;
    fc_controller_default_params(&d);
    fc_controller_literal_params(&l);
    ck_assert(d.liftest.enabled);
    ck_assert(!l.liftest.enabled); /* SPEC E20: the paper's design has no X1 */
}
END_TEST

/* --- the controller flying the point-mass airframe of eq (1), (2) with an alpha bias --- */

typedef struct {
    double max_track_err_late; /* max |p - p0| over [60, 120] s */
    double offset_end;         /* c^ at the end */
    double offset_err_late;    /* max |c^ - c| over [60, 120] s */
} bias_flight;

/* A lone leader (h = 0) follows a target turning on a 400 m circle at 100 m height, its
 * speed swinging 22.5 .. 37.5 m/s; the aircraft flies alpha_cmd + bias (eq (6) with eta = 1), the controller's
 * model is the nominal airframe. Plant: eq (2) by fc_alloc_forward of a nominal allocation
 * (the model with no offset), semi-implicit Euler at dt / 10. */
static bias_flight fly_with_alpha_bias(bool x1, double bias_rad)
{
    fc_controller_params p;
    fc_controller c;
    fc_alloc_state plant;
    bias_flight r = {0.0, 0.0, 0.0};
    const double dt = 0.01;
    double pos[3] = {0.0, 100.0, 0.0}, vel[3] = {30.0, 0.0, 0.0};
    uint32_t k;
    fc_controller_default_params(&p);
    p.id = 1;
    p.role = FC_ROLE_LEADER;
    p.hears_target = true;
    p.n_neighbours = 0;
    p.liftest.enabled = x1;
    ck_assert_int_eq(fc_alloc_init(&plant, &p.alloc), FC_OK);
    ck_assert_int_eq(fc_controller_init(&c, &p, fc_v3(0.0f, 100.0f, 0.0f), fc_v3(30.0f, 0.0f, 0.0f)),
                     FC_OK);
    for (k = 0; k < 12000; ++k) {
        double t = k * dt, v, theta, psi;
        fc_sensors s;
        fc_telemetry tel;
        fc_command cmd;
        int sub, j;
        s.step = k;
        for (j = 0; j < 3; ++j) {
            s.p.v[j] = (float)pos[j];
            s.q.v[j] = (float)vel[j];
        }
        v = sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]);
        theta = asin(vel[1] / v);
        psi = atan2(-vel[2], vel[0]); /* q = V (cos th cos psi, sin th, -cos th sin psi), eq (1) */
        s.airspeed = (float)v;
        s.theta = (float)theta;
        s.psi = (float)psi;
        s.target_valid = true;
        {
            /* a turn of radius 400 m (2.25 m/s^2 at 30 m/s: the bank the lift rotates
             * with), the phase advancing at (30 + 7.5 cos 0.05 t) / 400 rad/s */
            double ph = (30.0 * t + 150.0 * sin(0.05 * t)) / 400.0;
            double sp = (30.0 + 7.5 * cos(0.05 * t));
            s.target_p = fc_v3((float)(400.0 * sin(ph)), 100.0f, (float)(400.0 * cos(ph) - 400.0));
            s.target_q = fc_v3((float)(sp * cos(ph)), 0.0f, (float)(-sp * sin(ph)));
        }
        cmd = fc_controller_step(&c, &s, 0, 0, &tel);
        if (t >= 60.0) {
            double e = 0.0;
            for (j = 0; j < 3; ++j) {
                double d = pos[j] - s.target_p.v[j];
                e += d * d;
            }
            e = sqrt(e);
            r.max_track_err_late = e > r.max_track_err_late ? e : r.max_track_err_late;
            e = fabs(c.liftest.offset - p.alloc.cl_alpha * bias_rad);
            r.offset_err_late = e > r.offset_err_late ? e : r.offset_err_late;
        }
        cmd.alpha = (float)(cmd.alpha + bias_rad); /* the fault: eq (6), eta = 1 */
        for (sub = 0; sub < 10; ++sub) {
            double h = dt / 10.0, vv = sqrt(vel[0] * vel[0] + vel[1] * vel[1] + vel[2] * vel[2]);
            fc_vec3 a = fc_alloc_forward(&plant, cmd, (float)asin(vel[1] / vv),
                                         (float)atan2(-vel[2], vel[0]), (float)vv);
            for (j = 0; j < 3; ++j) {
                vel[j] += h * a.v[j];
                pos[j] += h * vel[j];
            }
        }
    }
    r.offset_end = c.liftest.offset;
    return r;
}

START_TEST(the_controller_estimates_an_alpha_bias_and_tracks_through_speed_changes)
{
    const double bias = 2.0 * M_PI / 180.0;
    fc_controller_params p;
    bias_flight on = fly_with_alpha_bias(true, bias), off = fly_with_alpha_bias(false, bias);
    double c;
    fc_controller_default_params(&p);
    c = p.alloc.cl_alpha * bias;
    /* X1 finds c = C_L^alpha b: the model's only error, so the FTESO's d^ converges to
     * (c - c^) s and c^ to c (6 time constants after 30 s); the 2 % allowance is the
     * FTESO's lag on d = (c - c^) s as q S swings (its derivative, bounded by gamma) */
    ck_assert_msg(on.offset_err_late <= 0.02 * c, "|c^ - c| = %g of c = %g", on.offset_err_late, c);
    ck_assert(off.offset_end == 0.0f);
    {
        /* with c in the model the biased aircraft flies as the unbiased one (the residual
         * (c - c^) s is e^-12 of c after 60 s: 1 % covers the FTESO's share of the
         * DFTE's lag in a turn); the lumped d^ carries 3 g of lift that rotates with
         * the bank it commands, and lags: the tracking error grows by half at least */
        bias_flight clean = fly_with_alpha_bias(false, 0.0);
        ck_assert_msg(fabs(on.max_track_err_late - clean.max_track_err_late) <=
                          0.01 * clean.max_track_err_late,
                      "tracking error: X1 %g m, no fault %g m", on.max_track_err_late,
                      clean.max_track_err_late);
        ck_assert_msg(off.max_track_err_late >= 1.5 * clean.max_track_err_late,
                      "tracking error: lumped %g m, no fault %g m", off.max_track_err_late,
                      clean.max_track_err_late);
    }
}
END_TEST

Suite *liftest_suite(void)
{
    Suite *s = suite_create("liftest");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, offset_follows_the_derived_first_order_response_at_any_airspeed);
    tcase_add_test(tc, offset_and_its_rate_stay_inside_their_bounds);
    tcase_add_test(tc, no_update_without_sensitivity_finite_input_or_enable);
    tcase_add_test(tc, invalid_fields_are_named);
    tcase_add_test(tc, presets_default_on_literal_off);
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, the_controller_estimates_an_alpha_bias_and_tracks_through_speed_changes);
    suite_add_tcase(s, tc);
    return s;
}
