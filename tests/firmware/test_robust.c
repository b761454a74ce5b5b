/* controller robustness (issue 8): long missions, counter wrap, API misuse, a
 * non-finite state, implausible inputs, the outgoing message on a bad step, the field a
 * status names. Each test was written to fail on the code before its fix. */
#include <math.h>
#include <string.h>

#include "fc_test.h"

static int state_finite(const fc_controller *c)
{
    return fc_v3_isfinite(c->dfte.p_est) && fc_v3_isfinite(c->dfte.q_est) &&
           fc_v3_isfinite(c->fteso.p_hat) && fc_v3_isfinite(c->fteso.q_hat) &&
           fc_v3_isfinite(c->fteso.d_hat) && fc_v3_isfinite(c->nitsm.integral) &&
           fc_v3_isfinite(c->switching.l1) && fc_v3_isfinite(c->switching.l2) &&
           fc_v3_isfinite(c->switching.integral);
}

/* The dynamic blocks of two controllers hold the same bits. */
static int same_state(const fc_controller *a, const fc_controller *b)
{
    return memcmp(&a->dfte, &b->dfte, sizeof a->dfte) == 0 &&
           memcmp(&a->fteso, &b->fteso, sizeof a->fteso) == 0 &&
           memcmp(&a->nitsm, &b->nitsm, sizeof a->nitsm) == 0 &&
           memcmp(&a->switching, &b->switching, sizeof a->switching) == 0 &&
           memcmp(&a->alloc, &b->alloc, sizeof a->alloc) == 0;
}

/* ---- item 4: long missions ---------------------------------------------------- */

/* h and h' of the outgoing message at step k against a double evaluation of the ring at
 * t = k dt (the float parameters taken exactly). The bound is the accuracy of the first
 * minute: the phase of a float angle below 8 rad is known to ulp(8)/2 = 4.8e-7 rad,
 * sin/cos add about 1 ulp, so |dh| <= R 2^-20 (0.48 mm at R = 500 m) and |dh'| <= R w 2^-20;
 * the first-minute samples are checked against the same bound. */
static void check_ring_at(const fc_controller_params *p, uint32_t k, double *worst)
{
    fc_controller c;
    fc_sensors s = canon_sensors(k, p->id);
    fc_neighbour_msg m;
    fc_telemetry t;
    const fc_formation_params *f = &p->formation;
    double a = (double)f->rate * ((double)k * (double)p->dt) + (double)f->phase;
    double r = f->radius, w = f->rate;
    double h[3], hd[3], bound_h = r * ldexp(1.0, -20), bound_hd = r * fabs(w) * ldexp(1.0, -20);
    int j;
    h[0] = r * cos(a);
    h[1] = f->height;
    h[2] = r * sin(a);
    hd[0] = -r * w * sin(a);
    hd[1] = 0.0;
    hd[2] = r * w * cos(a);
    ck_assert_int_eq(fc_controller_init(&c, p, s.p, s.q), FC_OK);
    fc_controller_step(&c, &s, 0, 0, &t);
    fc_controller_message(&c, &m);
    ck_assert_uint_eq(m.step, k);
    for (j = 0; j < 3; ++j) {
        double eh = fabs((double)m.h.v[j] - h[j]), ehd = fabs((double)m.h_dot.v[j] - hd[j]);
        ck_assert_msg(eh <= bound_h, "step %u: h[%d] = %.9g, double %.9g (|dh| %.3g > %.3g)", k, j,
                      (double)m.h.v[j], h[j], eh, bound_h);
        ck_assert_msg(ehd <= bound_hd, "step %u: h'[%d] = %.9g, double %.9g (%.3g > %.3g)", k, j,
                      (double)m.h_dot.v[j], hd[j], ehd, bound_hd);
        if (eh > *worst) {
            *worst = eh;
        }
    }
}

START_TEST(formation_offsets_stay_exact_over_a_30_day_mission)
{
    fc_controller_params p = canon_params(3);
    const uint32_t far[] = {1u << 24, (1u << 24) + 1u, (1u << 24) + 777u, 1u << 31,
                            (1u << 31) + 12345u, 259200000u /* 30 days at 100 Hz */,
                            4294967295u - 1000u, 4294967295u - 999u};
    double worst = 0.0;
    uint32_t k;
    size_t i;
    for (k = 0; k <= 6000u; k += 97u) { /* the first minute */
        check_ring_at(&p, k, &worst);
    }
    for (i = 0; i < sizeof far / sizeof far[0]; ++i) {
        check_ring_at(&p, far[i], &worst);
    }
    p.formation.rate = -0.37f; /* another rate, negative, with a phase beyond 2 pi */
    p.formation.phase = 9.0f;
    for (i = 0; i < sizeof far / sizeof far[0]; ++i) {
        check_ring_at(&p, far[i], &worst);
    }
}
END_TEST

/* ---- item 5: counter wrap ------------------------------------------------------ */

START_TEST(neighbour_messages_are_used_across_the_step_wrap)
{
    fc_controller c;
    fc_controller_params p = canon_params(2); /* hears 1 and 3 */
    fc_sensors s = canon_sensors(0xfffffffdu, 2);
    fc_telemetry t;
    uint32_t k = 0xfffffffdu;
    int i;
    p.max_neighbour_age = 2u;
    ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
    fc_controller_step(&c, &s, 0, 0, &t);
    for (i = 0; i < 6; ++i) { /* steps 0xfffffffe .. 3 */
        fc_neighbour_msg m[3];
        ++k;
        s.step = k;
        m[0] = canon_message(1, k - 1u);
        m[1] = canon_message(3, k - 2u); /* age 2 */
        m[2] = canon_message(3, k);      /* not older than k - 1: stale */
        fc_controller_step(&c, &s, m, 3, &t);
        ck_assert_msg(t.status == FC_OK, "step %u: %s", k, fc_status_name(t.status));
        ck_assert_msg(t.step_counts.used == 2u && t.step_counts.stale == 1u,
                      "step %u: used %u stale %u", k, t.step_counts.used, t.step_counts.stale);
        ck_assert_uint_eq(t.neighbour_age[0], 1u);
        ck_assert_uint_eq(t.neighbour_age[1], 2u);
    }
}
END_TEST

START_TEST(total_counters_saturate_instead_of_wrapping)
{
    fc_controller c;
    fc_controller_params p = canon_params(2);
    fc_sensors s = canon_sensors(0, 2);
    fc_telemetry t;
    ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
    c.total_counts.missing = 0xffffffffu - 1u; /* 62 days of two missing neighbours */
    fc_controller_step(&c, &s, 0, 0, &t);      /* two more */
    ck_assert_uint_eq(t.total_counts.missing, 0xffffffffu);
    s.step = 1;
    fc_controller_step(&c, &s, 0, 0, &t);
    ck_assert_uint_eq(t.total_counts.missing, 0xffffffffu);
}
END_TEST

/* ---- item 6: API misuse --------------------------------------------------------- */

START_TEST(misuse_writes_nothing_and_returns_a_status)
{
    static fc_controller garbage, before; /* static: 0xa5 bytes, not stack leftovers */
    fc_controller_params p = canon_params(1);
    fc_sensors s = canon_sensors(0, 1);
    fc_telemetry t, t_before;
    fc_neighbour_msg m, m_before;
    fc_command cmd;
    fc_vec3 u = fc_v3(7.0f, 7.0f, 7.0f);
    memset(&garbage, 0xa5, sizeof garbage);
    garbage.p.n_neighbours = 1000000; /* a garbage neighbour count */
    before = garbage;
    memset(&t, 0x5a, sizeof t);
    t_before = t;
    memset(&m, 0x5a, sizeof m);
    m_before = m;

    /* uninitialised: nothing of the controller or the outputs is written but the status */
    cmd = fc_controller_step(&garbage, &s, 0, 0, &t);
    ck_assert(cmd.thrust == 0.0f && cmd.alpha == 0.0f && cmd.phi == 0.0f);
    ck_assert_int_eq(t.status, FC_ERR_NOT_INITIALISED);
    t.status = t_before.status;
    ck_assert(memcmp(&t, &t_before, sizeof t) == 0);
    ck_assert(memcmp(&garbage, &before, sizeof garbage) == 0);
    ck_assert_int_eq(fc_controller_law(&garbage, &s, 0, 0, &u, &t), FC_ERR_NOT_INITIALISED);
    ck_assert(u.v[0] == 7.0f && memcmp(&t, &t_before, sizeof t) == 0);
    ck_assert_int_eq(fc_controller_commit(&garbage, fc_v3_zero(), &t), FC_ERR_NOT_INITIALISED);
    ck_assert_int_eq(fc_controller_message(&garbage, &m), FC_ERR_NOT_INITIALISED);
    ck_assert(memcmp(&m, &m_before, sizeof m) == 0);
    ck_assert_int_eq(fc_controller_reset(&garbage, s.p, s.q), FC_ERR_NOT_INITIALISED);
    ck_assert(memcmp(&garbage, &before, sizeof garbage) == 0);
    ck_assert(memcmp(&t, &t_before, sizeof t) == 0);

    /* NULL pointers */
    ck_assert_int_eq(fc_controller_law(0, &s, 0, 0, &u, &t), FC_ERR_NULL);
    ck_assert_int_eq(fc_controller_commit(0, fc_v3_zero(), &t), FC_ERR_NULL);
    ck_assert_int_eq(fc_controller_message(0, &m), FC_ERR_NULL);
    ck_assert_int_eq(fc_controller_reset(0, s.p, s.q), FC_ERR_NULL);
    ck_assert_int_eq(fc_controller_init(&garbage, &p, s.p, s.q), FC_OK);
    before = garbage;
    ck_assert_int_eq(fc_controller_law(&garbage, 0, 0, 0, &u, &t), FC_ERR_NULL);
    ck_assert_int_eq(fc_controller_law(&garbage, &s, 0, 0, 0, &t), FC_ERR_NULL);
    ck_assert_int_eq(fc_controller_message(&garbage, 0), FC_ERR_NULL);
    /* a bad message count, or messages announced but not passed */
    ck_assert_int_eq(fc_controller_law(&garbage, &s, 0, 3, &u, &t), FC_ERR_NULL);
    ck_assert_int_eq(fc_controller_law(&garbage, &s, &m, -1, &u, &t), FC_ERR_N_MESSAGES);
    ck_assert(memcmp(&garbage, &before, sizeof garbage) == 0);
    ck_assert(u.v[0] == 7.0f && memcmp(&t, &t_before, sizeof t) == 0);
    /* commit without a law of this step */
    ck_assert_int_eq(fc_controller_commit(&garbage, fc_v3_zero(), &t), FC_ERR_NO_PENDING_LAW);
    ck_assert(memcmp(&garbage, &before, sizeof garbage) == 0);
    /* a non-finite u_ach is refused and changes nothing */
    ck_assert_int_eq(fc_controller_law(&garbage, &s, 0, 0, &u, &t), FC_OK);
    before = garbage;
    ck_assert_int_eq(fc_controller_commit(&garbage, fc_v3(NAN, 0, 0), &t), FC_ERR_U_ACH);
    ck_assert(memcmp(&garbage, &before, sizeof garbage) == 0);
    ck_assert_int_eq(fc_controller_commit(&garbage, u, &t), FC_OK);
}
END_TEST

START_TEST(reset_restarts_from_the_measurement_and_keeps_the_parameters)
{
    fc_controller a, b;
    fc_controller_params p = canon_params(5);
    fc_sensors s = canon_sensors(0, 5);
    fc_telemetry ta, tb;
    fc_vec3 p1 = fc_v3(100.0f, 40.0f, -300.0f), q1 = fc_v3(-3.0f, 1.0f, 17.0f);
    uint32_t k;
    memset(&a, 0, sizeof a); /* the padding bytes alike */
    memset(&b, 0, sizeof b);
    ck_assert_int_eq(fc_controller_init(&a, &p, s.p, s.q), FC_OK);
    for (k = 0; k < 300; ++k) {
        s.step = k;
        s.p.v[2] += 0.1f;
        fc_controller_step(&a, &s, 0, 0, &ta);
    }
    ck_assert_int_eq(fc_controller_reset(&a, p1, q1), FC_OK);
    ck_assert_int_eq(fc_controller_init(&b, &p, p1, q1), FC_OK);
    ck_assert(memcmp(&a, &b, sizeof a) == 0); /* exactly a fresh init */
    ck_assert_int_eq(fc_controller_reset(&a, fc_v3(NAN, 0, 0), q1), FC_ERR_INITIAL_STATE);
    ck_assert(memcmp(&a, &b, sizeof a) == 0);
    s.step = 0;
    fc_controller_step(&a, &s, 0, 0, &ta);
    fc_controller_step(&b, &s, 0, 0, &tb);
    ck_assert(memcmp(&ta.cmd, &tb.cmd, sizeof ta.cmd) == 0);
}
END_TEST

/* ---- item 7: a non-finite internal state ----------------------------------------- */

static void poison(fc_controller *c, int block)
{
    switch (block) {
    case 0: c->dfte.p_est.v[1] = NAN; break;
    case 1: c->dfte.q_est.v[0] = INFINITY; break;
    case 2: c->fteso.d_hat.v[2] = NAN; break;
    case 3: c->fteso.p_hat.v[0] = -INFINITY; break;
    case 4: c->nitsm.integral.v[1] = NAN; break;
    case 5: c->switching.l1.v[0] = NAN; break;
    case 6: c->switching.integral.v[2] = INFINITY; break;
    default: c->alloc.last.alpha = NAN; break;
    }
}

START_TEST(a_non_finite_state_is_reported_and_recovers)
{
    int block;
    for (block = 0; block < 8; ++block) {
        fc_controller c;
        fc_controller_params p = canon_params(1);
        fc_sensors s = canon_sensors(0, 1);
        fc_telemetry t;
        uint32_t k;
        ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
        for (k = 0; k < 100; ++k) {
            s.step = k;
            s.p.v[0] += 0.2f;
            fc_controller_step(&c, &s, 0, 0, &t);
        }
        poison(&c, block);
        s.step = k++;
        s.p.v[0] += 0.2f;
        fc_controller_step(&c, &s, 0, 0, &t);
        ck_assert_msg(t.status == FC_WARN_STATE_RESET, "block %d: status %s", block,
                      fc_status_name(t.status));
        ck_assert_msg(state_finite(&c) && fc_isfinite(c.alloc.last.alpha), "block %d", block);
        for (; k < 300; ++k) {
            s.step = k;
            s.p.v[0] += 0.2f;
            s.p.v[1] += 0.01f;
            fc_controller_step(&c, &s, 0, 0, &t);
            ck_assert_msg(t.status == FC_OK, "block %d step %u: %s", block, k,
                          fc_status_name(t.status));
            /* the law runs again: a finite virtual control, allocated (not the held one) */
            ck_assert(fc_v3_isfinite(t.u) && (t.saturated & FC_SAT_INVALID) == 0u);
        }
        ck_assert(state_finite(&c));
    }
}
END_TEST

/* ---- item 8: implausible inputs ------------------------------------------------- */

/* Two controllers, one fed an implausible sample at step 50 and one a non-finite one,
 * end in the same state: one bad sample costs one sample. */
START_TEST(one_huge_position_sample_costs_one_sample)
{
    fc_controller a, b;
    fc_controller_params p = canon_params(1);
    fc_sensors s = canon_sensors(0, 1);
    fc_telemetry ta, tb;
    fc_command ca, cb;
    uint32_t k;
    ck_assert_int_eq(fc_controller_init(&a, &p, s.p, s.q), FC_OK);
    ck_assert_int_eq(fc_controller_init(&b, &p, s.p, s.q), FC_OK);
    for (k = 0; k < 400; ++k) {
        fc_sensors sa = s, sb = s;
        s.step = k;
        s.p.v[0] += 0.2f;
        sa = s;
        sb = s;
        if (k == 50) {
            sa.p.v[1] = 3.4e38f;
            sb.p.v[1] = NAN;
        }
        ca = fc_controller_step(&a, &sa, 0, 0, &ta);
        cb = fc_controller_step(&b, &sb, 0, 0, &tb);
        if (k == 50) {
            ck_assert_int_eq(ta.status, FC_WARN_SENSOR_IMPLAUSIBLE);
            ck_assert_int_eq(tb.status, FC_WARN_SENSOR_NONFINITE);
        } else {
            ck_assert_int_eq(ta.status, FC_OK);
        }
        ck_assert(memcmp(&ca, &cb, sizeof ca) == 0);
    }
    ck_assert(state_finite(&a));
    ck_assert(same_state(&a, &b));
}
END_TEST

/* 1000 epochs: after 30 nominal steps one sample has random fields at +-1e10 .. 3.4e38.
 * A twin fed the same steps, but with a NaN position (a sensor field was hit) or with the
 * target marked invalid (only target fields were hit) at that step, must end in the same
 * state: the implausible sample costs that one sample and nothing else. */
START_TEST(random_huge_samples_never_disable_the_controller)
{
    unsigned long long rng = 8;
    int epoch, disabled = 0;
    for (epoch = 0; epoch < 1000; ++epoch) {
        fc_controller c, twin;
        int id = 1 + epoch % CANON_N;
        fc_controller_params p = canon_params(id);
        fc_sensors s = canon_sensors(0, id);
        fc_telemetry t;
        uint32_t k;
        ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
        twin = c;
        for (k = 0; k < 60; ++k) {
            fc_sensors x, y;
            s.step = k;
            s.p.v[0] += 0.2f;
            x = s;
            y = s;
            if (k == 30) {
                float *field[13];
                int f, n = 0, j, own_hit = 0;
                for (j = 0; j < 3; ++j) {
                    field[n++] = &x.p.v[j];
                    field[n++] = &x.q.v[j];
                }
                field[n++] = &x.airspeed;
                field[n++] = &x.theta;
                field[n++] = &x.psi; /* the first 9 are the UAV's own sensors */
                for (j = 0; j < 3; ++j) {
                    field[n++] = &x.target_p.v[j];
                }
                field[n++] = &x.target_q.v[2];
                for (f = 0; f < n; ++f) {
                    if (test_uniform(&rng, 0, 1) < 0.2 || f == epoch % n) {
                        double mag = pow(10.0, test_uniform(&rng, 10.0, 38.5));
                        *field[f] = (float)(test_uniform(&rng, 0, 1) < 0.5 ? -mag : mag);
                        own_hit |= f < 9;
                    }
                }
                if (own_hit) {
                    y.p.v[0] = NAN;
                } else {
                    y.target_valid = false;
                }
            }
            fc_controller_step(&c, &x, 0, 0, &t);
            fc_controller_step(&twin, &y, 0, 0, &t);
        }
        if (!state_finite(&c) || !same_state(&c, &twin)) {
            ++disabled;
        }
    }
    ck_assert_int_eq(disabled, 0);
}
END_TEST

/* UAV 2 hears 1 and 3. A message of 1 with p~ = 1e20 must cost exactly that message. */
START_TEST(a_poisoned_neighbour_estimate_does_not_spread)
{
    fc_controller a, b;
    fc_controller_params p = canon_params(2);
    fc_sensors s = canon_sensors(0, 2);
    fc_telemetry ta, tb;
    uint32_t k;
    ck_assert_int_eq(fc_controller_init(&a, &p, s.p, s.q), FC_OK);
    ck_assert_int_eq(fc_controller_init(&b, &p, s.p, s.q), FC_OK);
    for (k = 0; k < 2000; ++k) { /* 20 s */
        fc_neighbour_msg m[2];
        s.step = k;
        m[0] = canon_message(1, k - 1u);
        m[1] = canon_message(3, k - 1u);
        if (k == 100) {
            m[0].p_est.v[0] = 1.0e20f;
        }
        fc_controller_step(&a, &s, k ? m : 0, k ? 2 : 0, &ta);
        /* b never gets that message */
        fc_controller_step(&b, &s, k == 0 ? 0 : k == 100 ? m + 1 : m, k == 0 ? 0 : k == 100 ? 1 : 2,
                           &tb);
        if (k == 100) {
            ck_assert_uint_eq(ta.step_counts.implausible, 1u);
            ck_assert_uint_eq(ta.step_counts.used, 1u);
        }
    }
    ck_assert_uint_eq(ta.total_counts.implausible, 1u);
    ck_assert(fc_v3_norm(fc_v3_sub(a.dfte.p_est, b.dfte.p_est)) == 0.0f);
    ck_assert(same_state(&a, &b));
}
END_TEST

/* The formation fields h, h', h'' are read by a leader's (16) only: a leader rejects a
 * message whose h alone is out of bounds (or NaN); a follower's (22), which never loads them,
 * uses it, and ends in the state of a follower fed the clean message, bit for bit. */
START_TEST(formation_fields_are_gated_where_they_are_read)
{
    static const int ids[2] = {2, 9}; /* a leader hearing 1 and 3, a follower hearing 1, 2, 10, 12 */
    static const int heard[2][4] = {{1, 3, 0, 0}, {1, 2, 10, 12}};
    int r;
    for (r = 0; r < 2; ++r) {
        fc_controller a, b;
        fc_controller_params p = canon_params(ids[r]);
        fc_sensors s = canon_sensors(1, ids[r]);
        fc_neighbour_msg clean[4], bad[4];
        fc_telemetry ta, tb;
        int j, n = r == 0 ? 2 : 4;
        bool leader = r == 0;
        ck_assert_int_eq(fc_controller_init(&a, &p, s.p, s.q), FC_OK);
        ck_assert_int_eq(fc_controller_init(&b, &p, s.p, s.q), FC_OK);
        a.next_step = 1u;
        b.next_step = 1u;
        for (j = 0; j < n; ++j) {
            clean[j] = canon_message(heard[r][j], 0u);
            bad[j] = clean[j];
        }
        bad[0].h.v[_i % 3] = _i < 3 ? 4.0e6f : NAN; /* beyond 2^20 m, or not a number */
        bad[0].h_dot.v[_i % 3] = _i < 3 ? 0.0f : NAN;
        fc_controller_step(&a, &s, bad, n, &ta);
        fc_controller_step(&b, &s, clean, n, &tb);
        if (leader) {
            ck_assert_uint_eq(ta.step_counts.used, (uint32_t)n - 1u);
            ck_assert_uint_eq(_i < 3 ? ta.step_counts.implausible : ta.step_counts.nonfinite, 1u);
        } else {
            ck_assert_uint_eq(ta.step_counts.used, (uint32_t)n);
            ck_assert_uint_eq(ta.step_counts.implausible + ta.step_counts.nonfinite, 0u);
            ck_assert(same_state(&a, &b));
        }
        ck_assert_uint_eq(tb.step_counts.used, (uint32_t)n);
    }
}
END_TEST

/* Inside the mission box, but 3 km from where its own last estimate and velocity put it. */
START_TEST(a_neighbour_estimate_far_from_its_history_is_rejected)
{
    fc_controller c;
    fc_controller_params p = canon_params(2);
    fc_sensors s = canon_sensors(0, 2);
    fc_telemetry t;
    uint32_t k;
    ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
    for (k = 0; k < 200; ++k) {
        fc_neighbour_msg m[2];
        s.step = k;
        m[0] = canon_message(1, k - 1u);
        m[1] = canon_message(3, k - 1u);
        if (k == 150) {
            m[1].p_est.v[2] += 3000.0f;
        }
        fc_controller_step(&c, &s, k ? m : 0, k ? 2 : 0, &t);
        if (k >= 1) {
            ck_assert_uint_eq(t.step_counts.used, k == 150 ? 1u : 2u);
            ck_assert_uint_eq(t.step_counts.implausible, k == 150 ? 1u : 0u);
        }
    }
    ck_assert_uint_eq(t.total_counts.implausible, 1u);
}
END_TEST

/* The gates' bound compares are their finiteness checks too (NaN and inf fail them), so
 * every bound must stay finite: an airframe as heavy as a float allows (accepted: the mass
 * has no upper bound) makes the dive-speed bound overflow, and without its cap an infinite
 * velocity would pass |inf| <= inf. */
START_TEST(the_bounds_reject_non_finite_inputs_for_any_airframe)
{
    fc_controller c;
    fc_controller_params p = canon_params(2);
    fc_sensors s = canon_sensors(0, 2);
    fc_neighbour_msg m[2];
    fc_telemetry t;
    p.alloc.mass = 3.4028235e38f;
    ck_assert_int_eq(fc_controller_init(&c, &p, s.p, s.q), FC_OK);
    ck_assert(isfinite(c.speed_max) && isfinite(c.airspeed_max) && isfinite(c.estimate_rate_max));
    fc_controller_step(&c, &s, 0, 0, &t);
    ck_assert_int_eq(t.status, FC_OK);
    s.step = 1;
    s.q.v[0] = INFINITY;
    fc_controller_step(&c, &s, 0, 0, &t);
    ck_assert_int_eq(t.status, FC_WARN_SENSOR_NONFINITE);
    s.q = canon_sensors(0, 2).q;
    /* neighbour messages: an infinite velocity is non-finite (not used), and one both
     * non-finite and flagged invalid counts as non-finite, as when finiteness came first */
    m[0] = canon_message(1, 1u);
    m[1] = canon_message(3, 1u);
    m[0].q_est.v[2] = -INFINITY;
    m[1].e_q.v[0] = NAN;
    m[1].valid = false;
    s.step = 2;
    fc_controller_step(&c, &s, m, 2, &t);
    ck_assert_int_eq(t.status, FC_OK);
    ck_assert_uint_eq(t.step_counts.nonfinite, 2u);
    ck_assert_uint_eq(t.step_counts.invalid, 0u);
    ck_assert_uint_eq(t.step_counts.used, 0u);
    ck_assert(state_finite(&c));
}
END_TEST

/* ---- item 9: the outgoing message on a step with bad sensors -------------------- */

START_TEST(a_bad_sensor_step_still_sends_the_current_step_flagged_invalid)
{
    fc_controller tx, rx;
    fc_controller_params pt = canon_params(1), pr = canon_params(2);
    fc_sensors st = canon_sensors(0, 1), sr = canon_sensors(0, 2);
    fc_neighbour_msg m[2];
    fc_telemetry t;
    ck_assert_int_eq(fc_controller_init(&tx, &pt, st.p, st.q), FC_OK);
    ck_assert_int_eq(fc_controller_init(&rx, &pr, sr.p, sr.q), FC_OK);
    fc_controller_step(&tx, &st, 0, 0, &t);
    fc_controller_step(&rx, &sr, 0, 0, &t);
    st.step = 1;
    st.q.v[1] = NAN;
    fc_controller_step(&tx, &st, 0, 0, &t);
    ck_assert_int_eq(t.status, FC_WARN_SENSOR_NONFINITE);
    ck_assert_int_eq(fc_controller_message(&tx, &m[0]), FC_OK);
    ck_assert_uint_eq(m[0].step, 1u);
    ck_assert(!m[0].valid);
    ck_assert(fc_v3_isfinite(m[0].p_est) && fc_v3_isfinite(m[0].e_q));
    m[1] = canon_message(3, 1);
    sr.step = 2;
    fc_controller_step(&rx, &sr, m, 2, &t);
    ck_assert_uint_eq(t.step_counts.invalid, 1u);
    ck_assert_uint_eq(t.step_counts.used, 1u);
    ck_assert_uint_eq(t.neighbour_age[0], 0u); /* neighbour 1: not used */
    st.step = 2;
    st.q.v[1] = 0.0f;
    fc_controller_step(&tx, &st, 0, 0, &t);
    fc_controller_message(&tx, &m[0]);
    ck_assert(m[0].valid && m[0].step == 2u);
}
END_TEST

/* ---- item 10b: the field a status names ------------------------------------------ */

START_TEST(status_codes_name_the_field_at_fault)
{
    fc_controller c;
    fc_controller_params p = canon_params(2);
    fc_vec3 z = fc_v3_zero();
    fc_status st;
    p.id = 0u;
    st = fc_controller_init(&c, &p, z, z);
    ck_assert_str_eq(fc_status_field(st), "id");
    p = canon_params(10);
    p.formation.height = 5.0f;
    st = fc_controller_init(&c, &p, z, z);
    ck_assert_str_eq(fc_status_field(st), "formation.height");
    p = canon_params(10);
    p.formation.radius = 5.0f;
    st = fc_controller_init(&c, &p, z, z);
    ck_assert_str_eq(fc_status_field(st), "formation.radius");
    p = canon_params(2);
    p.neighbour_ids[1] = 0u;
    st = fc_controller_init(&c, &p, z, z);
    ck_assert_str_eq(fc_status_field(st), "neighbour_ids");
}
END_TEST

Suite *robust_suite(void)
{
    Suite *s = suite_create("robust");
    TCase *tc = tcase_create("core");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, formation_offsets_stay_exact_over_a_30_day_mission);
    tcase_add_test(tc, neighbour_messages_are_used_across_the_step_wrap);
    tcase_add_test(tc, total_counters_saturate_instead_of_wrapping);
    tcase_add_test(tc, misuse_writes_nothing_and_returns_a_status);
    tcase_add_test(tc, reset_restarts_from_the_measurement_and_keeps_the_parameters);
    tcase_add_test(tc, a_non_finite_state_is_reported_and_recovers);
    tcase_add_test(tc, one_huge_position_sample_costs_one_sample);
    tcase_add_test(tc, random_huge_samples_never_disable_the_controller);
    tcase_add_test(tc, a_poisoned_neighbour_estimate_does_not_spread);
    tcase_add_test(tc, a_neighbour_estimate_far_from_its_history_is_rejected);
    tcase_add_loop_test(tc, formation_fields_are_gated_where_they_are_read, 0, 6);
    tcase_add_test(tc, the_bounds_reject_non_finite_inputs_for_any_airframe);
    tcase_add_test(tc, a_bad_sensor_step_still_sends_the_current_step_flagged_invalid);
    tcase_add_test(tc, status_codes_name_the_field_at_fault);
    suite_add_tcase(s, tc);
    return s;
}
