/* fc_msgmap and fc_node: the config message round trip (every field of
 * fc_controller_params), the per-step mappings, the neighbour history of fc_node. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "runtime_test.h"

#include "fc_msgmap.h"
#include "fc_node.h"

/* Every field of fc_controller_params, listed independently of fc_msgmap.c. */
#define MEMBER_SIZE(m) sizeof(((fc_controller_params *)0)->m)
#define PARAM_FIELDS(X)                                                                     \
    X(id) X(role) X(hears_target) X(target_weight) X(n_neighbours) X(neighbour_ids)        \
    X(neighbour_weights) X(max_neighbour_age) X(predict_neighbours) X(dt)                  \
    X(formation.radius) X(formation.rate) X(formation.phase) X(formation.height)           \
    X(dfte.sigma0) X(dfte.kp) X(dfte.kv) X(dfte.use_offsets)                               \
    X(fteso.kappa) X(fteso.k1) X(fteso.k2) X(fteso.k3) X(fteso.input)                      \
    X(nitsm.beta1) X(nitsm.beta2) X(nitsm.l3) X(nitsm.l4) X(nitsm.integral)                \
    X(switching.law) X(switching.adaptation) X(switching.sigma1) X(switching.sigma2)       \
    X(switching.l1_init) X(switching.w1) X(switching.v1) X(switching.chi)                  \
    X(switching.epsilon) X(switching.delta_s) X(switching.leak_rate) X(switching.l1_max)   \
    X(switching.sta_k)                                                                     \
    X(alloc.mass) X(alloc.gravity) X(alloc.rho) X(alloc.wing_area) X(alloc.cl0)            \
    X(alloc.cl_alpha) X(alloc.cd0) X(alloc.chord) X(alloc.span) X(alloc.thrust_min)        \
    X(alloc.thrust_max) X(alloc.alpha_max) X(alloc.phi_max) X(alloc.mode)                  \
    X(alloc.iterations) X(alloc.min_airspeed) X(alloc.trim_airspeed)

/* A parameter set where every field differs from the defaults and from each other. */
static void non_default_params(fc_controller_params *p)
{
    int j;
    memset(p, 0, sizeof *p);
    p->id = 513u;
    p->role = FC_ROLE_FOLLOWER;
    p->hears_target = true;
    p->target_weight = 0.75f;
    p->n_neighbours = FC_MAX_NEIGHBOURS - 1;
    for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
        p->neighbour_ids[j] = (uint16_t)(60000 + j);
        p->neighbour_weights[j] = 0.125f * (float)(j + 1);
    }
    p->max_neighbour_age = 4000000000u;
    p->predict_neighbours = false;
    p->dt = 0.0123f;
    p->formation.radius = 1.1f;
    p->formation.rate = -0.031f;
    p->formation.phase = 2.7f;
    p->formation.height = -24.5f;
    p->dfte.sigma0 = 0.26f;
    p->dfte.kp = 3.51f;
    p->dfte.kv = 2.49f;
    p->dfte.use_offsets = false;
    p->fteso.kappa = 0.55f;
    p->fteso.k1 = 18.5f;
    p->fteso.k2 = 108.5f;
    p->fteso.k3 = 216.5f;
    p->fteso.input = FC_FTESO_INPUT_COMMANDED;
    p->nitsm.beta1 = 0.61f;
    p->nitsm.beta2 = 0.7577f;
    p->nitsm.l3 = 0.62f;
    p->nitsm.l4 = 3.3f;
    p->nitsm.integral = FC_NITSM_LITERAL;
    p->switching.law = FC_SW_FSTA;
    p->switching.adaptation = FC_ADAPT_PAPER;
    p->switching.sigma1 = 0.71f;
    p->switching.sigma2 = 0.42f;
    p->switching.l1_init = 5.5f;
    p->switching.w1 = 5.25f;
    p->switching.v1 = 2.125f;
    p->switching.chi = 0.53f;
    p->switching.epsilon = 5.75f;
    p->switching.delta_s = 0.0011f;
    p->switching.leak_rate = 0.45f;
    p->switching.l1_max = 41.5f;
    for (j = 0; j < 4; ++j) {
        p->switching.sta_k[j] = 10.0f + (float)j * 1.5f;
    }
    p->alloc.mass = 1.55f;
    p->alloc.gravity = 9.80665f;
    p->alloc.rho = 1.2f;
    p->alloc.wing_area = 0.061f;
    p->alloc.cl0 = 0.061f;
    p->alloc.cl_alpha = 22.9f;
    p->alloc.cd0 = 0.051f;
    p->alloc.chord = 0.151f;
    p->alloc.span = 0.61f;
    p->alloc.thrust_min = 0.5f;
    p->alloc.thrust_max = 20.0f;
    p->alloc.alpha_max = 0.2f;
    p->alloc.phi_max = 0.9f;
    p->alloc.mode = FC_ALLOC_EQ13;
    p->alloc.iterations = 7;
    p->alloc.min_airspeed = 4.5f;
    p->alloc.trim_airspeed = 19.5f;
}

/* params -> msg -> LCM bytes -> msg -> params */
static void round_trip(const fc_controller_params *in, fc_vec3 p0, fc_vec3 q0, const fc_bus_policy *bus,
                       fc_controller_params *out, fc_vec3 *p0_out, fc_vec3 *q0_out, fc_bus_policy *bus_out)
{
    fc_config_msg cm;
    fcswarm_node_config_t dec;
    char err[256];
    int n, len;
    void *buf;
    fc_params_to_msg(in, p0, q0, bus, &cm);
    n = fcswarm_node_config_t_encoded_size(&cm.msg);
    ck_assert_int_gt(n, 0);
    buf = malloc((size_t)n);
    len = fcswarm_node_config_t_encode(buf, 0, n, &cm.msg);
    ck_assert_int_eq(len, n);
    memset(&dec, 0, sizeof dec);
    ck_assert_int_eq(fcswarm_node_config_t_decode(buf, 0, n, &dec), n);
    memset(out, 0x5a, sizeof *out); /* from_msg must clear it, padding included */
    ck_assert_msg(fc_params_from_msg(&dec, out, p0_out, q0_out, bus_out, err, sizeof err) == 0, "%s", err);
    fcswarm_node_config_t_decode_cleanup(&dec);
    free(buf);
}

START_TEST(config_round_trip_is_lossless)
{
    fc_controller_params in, out;
    fc_vec3 p0 = fc_v3(-151.0f, 11.25f, 1747.5f), q0 = fc_v3(19.75f, -0.5f, 0.0625f), p0o, q0o;
    fc_bus_policy bus = {2.5, FCSWARM_NODE_CONFIG_T_ON_TIMEOUT_HOLD}, buso;
    fc_controller_params def;
    non_default_params(&in);
    /* the test value really is not the default anywhere */
    memset(&def, 0, sizeof def);
    fc_controller_default_params(&def);
#define NOT_DEFAULT(m) \
    ck_assert_msg(memcmp(&in.m, &def.m, MEMBER_SIZE(m)) != 0, "test value of " #m " is the default");
    PARAM_FIELDS(NOT_DEFAULT)
#undef NOT_DEFAULT
    round_trip(&in, p0, q0, &bus, &out, &p0o, &q0o, &buso);
#define SAME(m) ck_assert_msg(memcmp(&in.m, &out.m, MEMBER_SIZE(m)) == 0, #m " changed in the round trip");
    PARAM_FIELDS(SAME)
#undef SAME
    ck_assert(memcmp(&in, &out, sizeof in) == 0);
    ck_assert(memcmp(&p0, &p0o, sizeof p0) == 0);
    ck_assert(memcmp(&q0, &q0o, sizeof q0) == 0);
    ck_assert(buso.timeout_s == 2.5);
    ck_assert_int_eq(buso.on_timeout, FCSWARM_NODE_CONFIG_T_ON_TIMEOUT_HOLD);
}
END_TEST

START_TEST(config_round_trip_keeps_every_byte_of_every_field)
{
    /* any bit pattern in a float or integer field survives (NaN payloads included) */
    static const unsigned char patterns[] = {0xa5, 0x5a, 0xff, 0x7f};
    size_t t;
    for (t = 0; t < sizeof patterns; ++t) {
        fc_controller_params in, out;
        fc_vec3 p0, q0, p0o, q0o;
        memset(&in, patterns[t], sizeof in);
        memset(&p0, patterns[t], sizeof p0);
        memset(&q0, patterns[t], sizeof q0);
        in.hears_target = true; /* bools must hold 0 or 1 */
        in.predict_neighbours = true;
        in.dfte.use_offsets = true;
        in.n_neighbours = FC_MAX_NEIGHBOURS;
        in.max_neighbour_age &= 0x7fffffffu;
        round_trip(&in, p0, q0, NULL, &out, &p0o, &q0o, NULL);
#define SAME(m) \
    ck_assert_msg(memcmp(&in.m, &out.m, MEMBER_SIZE(m)) == 0, #m " changed (pattern 0x%02x)", patterns[t]);
        PARAM_FIELDS(SAME)
#undef SAME
        ck_assert(memcmp(&p0, &p0o, sizeof p0) == 0);
        ck_assert(memcmp(&q0, &q0o, sizeof q0) == 0);
    }
}
END_TEST

START_TEST(params_struct_has_not_grown)
{
    /* Guard: fc_controller_params gained or lost a field. Update fc_params_to_msg /
     * fc_params_from_msg (sitl/common/fc_msgmap.c), lcmtypes/node_config_t.lcm and
     * PARAM_FIELDS above, then this size. */
    size_t listed = 0;
#define ADD(m) listed += MEMBER_SIZE(m);
    PARAM_FIELDS(ADD)
#undef ADD
#if FC_MAX_NEIGHBOURS == 8
    ck_assert_uint_eq(sizeof(fc_controller_params), 284u);
#endif
    ck_assert_uint_le(listed, sizeof(fc_controller_params));
    ck_assert_uint_ge(listed + 16u, sizeof(fc_controller_params)); /* only padding is not listed */
}
END_TEST

START_TEST(config_from_msg_rejects_what_the_struct_cannot_hold)
{
    fc_controller_params p, q;
    fc_config_msg cm;
    char err[256];
    fc_controller_default_params(&p);
    p.n_neighbours = 2;
    fc_params_to_msg(&p, fc_v3_zero(), fc_v3_zero(), NULL, &cm);
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), 0);

    cm.msg.n_neighbours = FC_MAX_NEIGHBOURS + 1;
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
    ck_assert_msg(strstr(err, "n_neighbours") != NULL, "%s", err);
    cm.msg.n_neighbours = -1;
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
    cm.msg.n_neighbours = 2;
    cm.ids[1] = 70000;
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
    ck_assert_msg(strstr(err, "neighbour_ids[1]") != NULL, "%s", err);
    cm.ids[1] = 2;
    cm.msg.id = -3;
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
    cm.msg.id = 1;
    cm.msg.max_neighbour_age = -1;
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
    ck_assert_msg(strstr(err, "max_neighbour_age") != NULL, "%s", err);
    cm.msg.max_neighbour_age = 1;
    cm.msg.n_slots = 1; /* fewer slots than neighbours */
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
}
END_TEST

START_TEST(sensors_and_neighbour_mappings_copy_the_floats)
{
    fcswarm_sensors_t s;
    fcswarm_target_t t;
    fc_sensors out;
    fc_neighbour_msg m, back;
    fcswarm_neighbour_t nm;
    int j;
    memset(&s, 0, sizeof s);
    memset(&t, 0, sizeof t);
    s.step = 41;
    s.id = 3;
    for (j = 0; j < 3; ++j) {
        s.p[j] = 1000.1f + (float)j;
        s.q[j] = -3.3f * (float)j;
        t.p[j] = 7.7f * (float)j;
        t.q[j] = 0.3f + (float)j;
    }
    s.airspeed = 17.25f;
    s.theta = 0.0123f;
    s.psi = -3.1f;
    t.step = 41;
    fc_sensors_from_msgs(&s, &t, &out);
    ck_assert_uint_eq(out.step, 41u);
    ck_assert(out.target_valid);
    for (j = 0; j < 3; ++j) {
        ck_assert(out.p.v[j] == s.p[j] && out.q.v[j] == s.q[j]);
        ck_assert(out.target_p.v[j] == t.p[j] && out.target_q.v[j] == t.q[j]);
    }
    ck_assert(out.airspeed == s.airspeed && out.theta == s.theta && out.psi == s.psi);
    t.step = 40; /* a target of another step is no target */
    fc_sensors_from_msgs(&s, &t, &out);
    ck_assert(!out.target_valid);
    fc_sensors_from_msgs(&s, NULL, &out);
    ck_assert(!out.target_valid);

    memset(&m, 0, sizeof m);
    m.id = 7;
    m.step = 99;
    m.valid = true;
    for (j = 0; j < 3; ++j) {
        m.p_est.v[j] = 1.5f + (float)j;
        m.q_est.v[j] = 2.5f + (float)j;
        m.h.v[j] = 3.5f + (float)j;
        m.h_dot.v[j] = 4.5f + (float)j;
        m.e_p.v[j] = 5.5f + (float)j;
        m.e_q.v[j] = 6.5f + (float)j;
    }
    fc_neighbour_to_msg(&m, 990000, &nm);
    ck_assert_int_eq(nm.utime, 990000);
    ck_assert_int_eq(nm.valid, 1);
    fc_neighbour_from_msg(&nm, &back);
    ck_assert(memcmp(&m, &back, sizeof m) == 0);
    m.valid = false;
    fc_neighbour_to_msg(&m, 990000, &nm);
    ck_assert_int_eq(nm.valid, 0);
    fc_neighbour_from_msg(&nm, &back);
    ck_assert(!back.valid);
}
END_TEST


/* A follower with one neighbour (UAV 1) for the fc_node tests. */
static void follower_params(fc_controller_params *p)
{
    fc_controller_default_params(p);
    p->id = 2u;
    p->role = FC_ROLE_FOLLOWER;
    p->n_neighbours = 1;
    p->neighbour_ids[0] = 1u;
}

static void neighbour_of(int32_t id, int32_t step, fcswarm_neighbour_t *m)
{
    memset(m, 0, sizeof *m);
    m->id = id;
    m->step = step;
    m->valid = 1;
    m->p_est[1] = 100.0f;
    m->q_est[0] = 20.0f;
}

START_TEST(node_uses_the_message_of_the_previous_step_even_if_one_step_ahead_arrived)
{
    static fc_node node;
    fc_controller_params p;
    fcswarm_sensors_t s;
    fcswarm_neighbour_t m, out;
    fcswarm_telemetry_t tel;
    fcswarm_command_t cmd;
    follower_params(&p);
    ck_assert_int_eq(fc_node_init(&node, &p, fc_v3(0.0f, 100.0f, 0.0f), fc_v3(20.0f, 0.0f, 0.0f)), FC_OK);
    memset(&s, 0, sizeof s);
    s.id = 2;
    s.step = 0;
    s.utime = 0;
    s.p[1] = 100.0f;
    s.q[0] = 20.0f;
    s.airspeed = 20.0f;
    fc_node_compute(&node, &s, NULL, &out, &tel, &cmd);
    ck_assert_int_eq(out.step, 0);
    ck_assert_int_eq(out.id, 2);
    ck_assert_int_eq(tel.step_missing, 1); /* step 0: nothing yet */
    ck_assert_int_eq(cmd.step, 0);
    ck_assert_int_eq(cmd.id, 2);

    neighbour_of(9, 0, &m); /* not a neighbour */
    ck_assert_int_eq(fc_node_put_neighbour(&node, &m), -1);
    neighbour_of(1, 0, &m);
    ck_assert_int_eq(fc_node_put_neighbour(&node, &m), 0);
    neighbour_of(1, 1, &m); /* already one step ahead */
    ck_assert_int_eq(fc_node_put_neighbour(&node, &m), 0);
    ck_assert(fc_node_has_neighbour(&node, 0, 0));
    ck_assert(fc_node_has_neighbour(&node, 0, 1));
    ck_assert(!fc_node_has_neighbour(&node, 0, 2));

    s.step = 1;
    s.utime = 10000;
    fc_node_compute(&node, &s, NULL, &out, &tel, &cmd);
    ck_assert_int_eq(tel.step_used, 1);  /* the step-0 message */
    ck_assert_int_eq(tel.step_stale, 0); /* the step-1 one was not offered */
    ck_assert_int_eq(tel.step_missing, 0);
    ck_assert_int_eq(tel.utime, 10000);
    ck_assert_int_eq(out.utime, 10000);

    s.step = 2;
    s.utime = 20000;
    fc_node_compute(&node, &s, NULL, &out, &tel, &cmd);
    ck_assert_int_eq(tel.step_used, 1); /* now the step-1 message */
    ck_assert_int_eq(tel.step_stale, 0);
}
END_TEST

/* The int32 wire step turns negative at 2^31 steps (248 days at 100 Hz) and wraps at
 * 2^32: the node must keep using the message of step k - 1 across both, and the int32
 * telemetry counters saturate instead of turning negative. */
START_TEST(node_keeps_hearing_its_neighbour_across_the_step_sign_change_and_wrap)
{
    static fc_node node;
    const uint32_t starts[2] = {0x7ffffffcu, 0xfffffffcu};
    int r, i;
    for (r = 0; r < 2; ++r) {
        fc_controller_params p;
        fcswarm_sensors_t s;
        fcswarm_neighbour_t m, out;
        fcswarm_telemetry_t tel;
        fcswarm_command_t cmd;
        uint32_t k = starts[r];
        follower_params(&p);
        ck_assert_int_eq(fc_node_init(&node, &p, fc_v3(0.0f, 100.0f, 0.0f), fc_v3(20.0f, 0.0f, 0.0f)),
                         FC_OK);
        memset(&s, 0, sizeof s);
        s.id = 2;
        s.p[1] = 100.0f;
        s.q[0] = 20.0f;
        s.airspeed = 20.0f;
        for (i = 0; i < 8; ++i, ++k) {
            s.step = (int32_t)k;
            if (i > 0) {
                neighbour_of(1, (int32_t)(k - 1u), &m);
                ck_assert_int_eq(fc_node_put_neighbour(&node, &m), 0);
                ck_assert(fc_node_has_neighbour(&node, 0, k - 1u));
                neighbour_of(1, (int32_t)(k - 3u), &m); /* a late old one must not replace it */
                (void)fc_node_put_neighbour(&node, &m);
                ck_assert(fc_node_has_neighbour(&node, 0, k - 1u));
            }
            fc_node_compute(&node, &s, NULL, &out, &tel, &cmd);
            ck_assert_int_eq(out.step, s.step);
            if (i > 0) {
                ck_assert_msg(tel.step_used == 1, "step %u: used %d", (unsigned)k, (int)tel.step_used);
                ck_assert_int_eq(tel.neighbour_age[0], 1);
            }
        }
    }
    /* counters beyond INT32_MAX */
    {
        fc_telemetry t;
        fcswarm_telemetry_t lt;
        memset(&t, 0, sizeof t);
        t.total_counts.missing = 0x80000005u;
        t.total_counts.used = 0xffffffffu;
        fc_telemetry_to_msg(&t, NULL, 2, 0, &lt);
        ck_assert_int_eq(lt.total_missing, INT32_MAX);
        ck_assert_int_eq(lt.total_used, INT32_MAX);
    }
}
END_TEST

Suite *msgmap_suite(void)
{
    Suite *s = suite_create("msgmap");
    TCase *tc = tcase_create("mappings");
    tcase_add_test(tc, config_round_trip_is_lossless);
    tcase_add_test(tc, config_round_trip_keeps_every_byte_of_every_field);
    tcase_add_test(tc, params_struct_has_not_grown);
    tcase_add_test(tc, config_from_msg_rejects_what_the_struct_cannot_hold);
    tcase_add_test(tc, sensors_and_neighbour_mappings_copy_the_floats);
    tcase_add_test(tc, node_uses_the_message_of_the_previous_step_even_if_one_step_ahead_arrived);
    tcase_add_test(tc, node_keeps_hearing_its_neighbour_across_the_step_sign_change_and_wrap);
    suite_add_tcase(s, tc);
    return s;
}
