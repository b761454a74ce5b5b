/* accest (X2): the DFTE's integral of its own velocity correction, alone and in the
 * controller's upper layer following a target of constant acceleration. */
#include <math.h>

#include "fc_test.h"

static fc_accest_params default_accest(void)
{
    fc_controller_params p;
    fc_controller_default_params(&p);
    return p.accest;
}

START_TEST(estimate_integrates_the_correction_inside_its_bound)
{
    fc_accest_params ap = default_accest();
    fc_accest_state st;
    const float dt = 0.01f;
    fc_vec3 corr = fc_v3(1.0f, -2.0f, 0.0f), used;
    int k;
    ck_assert_int_eq(fc_accest_init(&st, &ap), FC_OK);
    for (k = 1; k <= 100; ++k) {
        used = fc_accest_step(&st, &ap, corr, dt);
        /* explicit Euler: the value returned is the one before this step's update */
        ck_assert(fabsf(used.v[0] - ap.rate * dt * (float)(k - 1)) <= 1e-5f);
    }
    /* a^' = lambda correction: after 1 s, lambda (1, -2, 0) */
    ck_assert(fabsf(st.accel.v[0] - ap.rate) <= 1e-5f);
    ck_assert(fabsf(st.accel.v[1] + 2.0f * ap.rate) <= 1e-5f);
    ck_assert(st.accel.v[2] == 0.0f);
    for (k = 0; k < 100000; ++k) {
        (void)fc_accest_step(&st, &ap, fc_v3(1.0e3f, -1.0e3f, 0.0f), dt);
        ck_assert(fabsf(st.accel.v[0]) <= ap.max_accel && fabsf(st.accel.v[1]) <= ap.max_accel);
    }
    ck_assert(st.accel.v[0] == ap.max_accel && st.accel.v[1] == -ap.max_accel);
    used = st.accel;
    (void)fc_accest_step(&st, &ap, fc_v3((float)NAN, 0.0f, 0.0f), dt);
    ck_assert(st.accel.v[0] == used.v[0] && st.accel.v[1] == used.v[1]);
    fc_accest_reset(&st);
    ck_assert(st.accel.v[0] == 0.0f && st.accel.v[1] == 0.0f);
    ap.enabled = false;
    (void)fc_accest_step(&st, &ap, corr, dt);
    ck_assert(st.accel.v[0] == 0.0f);
}
END_TEST

START_TEST(invalid_fields_are_named)
{
    fc_accest_params good = default_accest(), p;
    fc_accest_state st;
    const float bad[] = {0.0f, -1.0f, (float)NAN, (float)INFINITY, 1.0e4f};
    unsigned i;
    ck_assert_int_eq(fc_accest_init(0, &good), FC_ERR_NULL);
    ck_assert_int_eq(fc_accest_init(&st, 0), FC_ERR_NULL);
    for (i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        p = good;
        p.rate = bad[i];
        ck_assert_int_eq(fc_accest_init(&st, &p), FC_ERR_ACCEST_RATE);
        p = good;
        p.max_accel = bad[i];
        ck_assert_int_eq(fc_accest_init(&st, &p), FC_ERR_ACCEST_MAX_ACCEL);
    }
    ck_assert_str_eq(fc_status_field(FC_ERR_ACCEST_RATE), "accest.rate");
    {
        fc_controller_params d, l;
        fc_controller_default_params(&d);
        fc_controller_literal_params(&l);
        ck_assert(d.accest.enabled);
        ck_assert(!l.accest.enabled); /* SPEC E20: (16) as printed */
    }
}
END_TEST

/* The velocity lag of a lone leader's DFTE (h = 0, hearing the target only) behind a
 * target accelerating at a along x, over [60, 90] s: max |q~ - q0|. */
static double velocity_lag(bool x2, double a)
{
    fc_controller_params p;
    fc_controller c;
    double worst = 0.0;
    uint32_t k;
    fc_controller_default_params(&p);
    p.id = 1;
    p.role = FC_ROLE_LEADER;
    p.hears_target = true;
    p.n_neighbours = 0;
    p.accest.enabled = x2;
    ck_assert_int_eq(fc_controller_init(&c, &p, fc_v3(0.0f, 100.0f, 0.0f), fc_v3(20.0f, 0.0f, 0.0f)),
                     FC_OK);
    for (k = 0; k < 9000; ++k) {
        double t = k * 0.01;
        fc_sensors s;
        fc_vec3 u;
        s.step = k;
        /* the target: x = 20 t + a t^2 / 2 (starting at the UAV) */
        s.target_valid = true;
        s.target_p = fc_v3((float)(20.0 * t + 0.5 * a * t * t), 100.0f, 0.0f);
        s.target_q = fc_v3((float)(20.0 + a * t), 0.0f, 0.0f);
        s.p = s.target_p; /* the UAV's own state does not enter (16) */
        s.q = s.target_q;
        s.airspeed = s.q.v[0];
        s.theta = 0.0f;
        s.psi = 0.0f;
        if (t >= 60.0) {
            double e = fabs((double)c.dfte.q_est.v[0] - s.target_q.v[0]);
            worst = e > worst ? e : worst;
        }
        ck_assert_int_eq(fc_controller_law(&c, &s, 0, 0, &u, 0), FC_OK);
        ck_assert_int_eq(fc_controller_commit(&c, u, 0), FC_OK);
    }
    return worst;
}

START_TEST(a_constant_acceleration_is_followed_without_velocity_lag)
{
    fc_controller_params p;
    const double a = 0.5; /* m/s^2 */
    double lag16, lag_x2, derived;
    fc_controller_default_params(&p);
    /* (16) alone: q~' = -kv sig^s0(q~ - q0) = a at the lag e = (a / kv)^(1/s0) */
    derived = pow(a / p.dfte.kv, 1.0 / p.dfte.sigma0);
    lag16 = velocity_lag(false, a);
    lag_x2 = velocity_lag(true, a);
    ck_assert_msg(fabs(lag16 - derived) <= 0.05 * derived, "lag of (16): %g m/s, derived %g", lag16,
                  derived);
    /* X2: a^ = a and sum_q = 0 at the equilibrium (zero lag); after 60 s (30 time
     * constants 1/lambda) what is left is the float rounding of q~ at 20..65 m/s (4e-6 m/s
     * a step) through the steep sig^0.5 near 0: two orders of magnitude below (16)'s lag */
    ck_assert_msg(lag_x2 <= 0.01 * derived, "lag with X2: %g m/s (16: %g)", lag_x2, lag16);
}
END_TEST

Suite *accest_suite(void)
{
    Suite *s = suite_create("accest");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, estimate_integrates_the_correction_inside_its_bound);
    tcase_add_test(tc, invalid_fields_are_named);
    tcase_add_test(tc, a_constant_acceleration_is_followed_without_velocity_lag);
    suite_add_tcase(s, tc);
    return s;
}
