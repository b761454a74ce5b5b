/* fc_msgmap and fc_node: the config message round trip (every field of
 * fc_controller_params), the per-step mappings, the neighbour history of fc_node. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "runtime_test.h"

#include "fc_msgmap.h"
#include "fc_node.h"

/* The fields of fc_controller_params outside fc_param_table.h; with the table's rows,
 * every field (params_struct_has_not_grown checks that nothing else is left). */
#define MEMBER_SIZE(m) sizeof(((fc_controller_params *)0)->m)
#define TOPOLOGY_FIELDS(X)                                                                  \
    X(id) X(role) X(hears_target) X(target_weight) X(n_neighbours) X(neighbour_ids)        \
    X(neighbour_weights)

/* For each row of the table: X(name, the field in *pa, the field in *pb). */
#define ROW_PAIR(X, block, field, name, kind, def, lit, lo, hi, range, status, load, key,   \
                 choices)                                                                   \
    X(name, FC_PARAM_REF(pa, block, field), FC_PARAM_REF(pb, block, field))
#define EVERY_ROW(X) FC_PARAM_TABLE(ROW_PAIR, X)

/* Every field of *pa and *pb has the same bytes; the first one that differs is named. */
static void assert_same_fields(const fc_controller_params *pa, const fc_controller_params *pb,
                               const char *what)
{
#define SAME_TOPOLOGY(m) \
    ck_assert_msg(memcmp(&pa->m, &pb->m, MEMBER_SIZE(m)) == 0, #m " changed (%s)", what);
#define SAME_ROW(name, a, b) \
    ck_assert_msg(memcmp(&(a), &(b), sizeof(a)) == 0, #name " changed (%s)", what);
    TOPOLOGY_FIELDS(SAME_TOPOLOGY)
    EVERY_ROW(SAME_ROW)
#undef SAME_TOPOLOGY
#undef SAME_ROW
}

/* A parameter set where every field differs from the defaults and from each other. */
#define ALTER_ROW(A, block, field, name, kind, def, lit, lo, hi, range, status, load, key, \
                  choices)                                                                 \
    ALTER_##kind(FC_PARAM_REF(p, block, field), hi);                                        \
    ++row;
#define ALTER_F(x, hi) (x) = (x) * 1.0625f + 0.03125f * (float)(row + 1)
#define ALTER_I(x, hi) (x) = (x) + 1 + row % 2
#define ALTER_U(x, hi) (x) = (x) + 4000000000u /* beyond int32: the widening is exercised */
#define ALTER_E(x, hi) (x) = ((int)(x) + 1) % ((hi) + 1)
#define ALTER_B(x, hi) (x) = !(x)
static void non_default_params(fc_controller_params *p)
{
    int j, row = 0;
    memset(p, 0, sizeof *p);
    fc_controller_default_params(p);
    p->id = 513u;
    p->role = FC_ROLE_FOLLOWER;
    p->hears_target = true;
    p->target_weight = 0.75f;
    p->n_neighbours = FC_MAX_NEIGHBOURS - 1;
    for (j = 0; j < FC_MAX_NEIGHBOURS; ++j) {
        p->neighbour_ids[j] = (uint16_t)(60000 + j);
        p->neighbour_weights[j] = 0.125f * (float)(j + 1);
    }
    FC_PARAM_TABLE(ALTER_ROW, 0)
}
#undef ALTER_ROW
#undef ALTER_F
#undef ALTER_I
#undef ALTER_U
#undef ALTER_E
#undef ALTER_B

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
    {
        const fc_controller_params *pa = &in, *pb = &def;
#define NOT_DEFAULT_TOPOLOGY(m) \
    ck_assert_msg(memcmp(&pa->m, &pb->m, MEMBER_SIZE(m)) != 0, "test value of " #m " is the default");
#define NOT_DEFAULT_ROW(name, a, b) \
    ck_assert_msg(memcmp(&(a), &(b), sizeof(a)) != 0, "test value of " #name " is the default");
        TOPOLOGY_FIELDS(NOT_DEFAULT_TOPOLOGY)
        EVERY_ROW(NOT_DEFAULT_ROW)
#undef NOT_DEFAULT_TOPOLOGY
#undef NOT_DEFAULT_ROW
    }
    round_trip(&in, p0, q0, &bus, &out, &p0o, &q0o, &buso);
    assert_same_fields(&in, &out, "round trip");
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
        char what[32];
        in.hears_target = true; /* bools must hold 0 or 1 */
#define BOOL_TRUE(A, block, field, name, kind, def, lit, lo, hi, range, status, load, key, \
                  choices)                                                                 \
    BOOL_TRUE_##kind(FC_PARAM_REF(&in, block, field))
#define BOOL_TRUE_B(x) (x) = true;
#define BOOL_TRUE_F(x)
#define BOOL_TRUE_I(x)
#define BOOL_TRUE_U(x)
#define BOOL_TRUE_E(x)
        FC_PARAM_TABLE(BOOL_TRUE, 0)
        in.n_neighbours = FC_MAX_NEIGHBOURS;
        round_trip(&in, p0, q0, NULL, &out, &p0o, &q0o, NULL);
        snprintf(what, sizeof what, "pattern 0x%02x", patterns[t]);
        assert_same_fields(&in, &out, what);
        ck_assert(memcmp(&p0, &p0o, sizeof p0) == 0);
        ck_assert(memcmp(&q0, &q0o, sizeof q0) == 0);
    }
}
END_TEST

/* A flat struct of the topology fields and one member per table row, in order and in
 * the rows' types: laid out like fc_controller_params exactly when nothing else is in it
 * (every block struct is 4-byte aligned, so its own padding is where the flat one's is). */
#define MIRROR_ROW(A, block, field, name, kind, def, lit, lo, hi, range, status, load, key, \
                   choices)                                                                \
    MIRROR_##kind name;
#define MIRROR_F float
#define MIRROR_I int
#define MIRROR_U uint32_t
#define MIRROR_E int /* every fc_* enum is int-sized (checked below for the ones in use) */
#define MIRROR_B bool
struct params_mirror {
    uint16_t id;
    bool hears_target;
    fc_role role;
    float target_weight;
    int n_neighbours;
    uint16_t neighbour_ids[FC_MAX_NEIGHBOURS];
    float neighbour_weights[FC_MAX_NEIGHBOURS];
    FC_PARAM_TABLE(MIRROR_ROW, 0)
};

START_TEST(params_struct_has_not_grown)
{
    /* Guard: fc_controller_params gained a field that neither fc_param_table.h nor
     * TOPOLOGY_FIELDS lists (so fc_msgmap.c would not carry it). A parameter needs a row
     * in firmware/include/fc_param_table.h; a topology field: fc_msgmap.c,
     * node_config_t.lcm and TOPOLOGY_FIELDS above. */
    size_t listed = 0;
    const fc_controller_params *pa = 0, *pb = 0;
#define ADD_TOPOLOGY(m) listed += MEMBER_SIZE(m);
#define ADD_ROW(name, a, b) listed += sizeof(a);
    TOPOLOGY_FIELDS(ADD_TOPOLOGY)
    EVERY_ROW(ADD_ROW)
#undef ADD_TOPOLOGY
#undef ADD_ROW
    (void)pa;
    (void)pb;
    ck_assert_uint_eq(sizeof(fc_role), sizeof(int));
    ck_assert_uint_eq(sizeof(fc_switching_law), sizeof(int));
    ck_assert_uint_eq(sizeof(struct params_mirror), sizeof(fc_controller_params));
    ck_assert_uint_le(listed, sizeof(fc_controller_params));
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
    /* max_neighbour_age, a uint32_t, is the table's first integer row */
    cm.integers[0] = -1;
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
    ck_assert_msg(strstr(err, "max_neighbour_age") != NULL, "%s", err);
    cm.integers[0] = (int64_t)UINT32_MAX + 1;
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
    cm.integers[0] = 1;
    cm.msg.n_reals = FC_MSGMAP_N_REALS - 1; /* another build's table */
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), -1);
    ck_assert_msg(strstr(err, "fc_param_table.h") != NULL, "%s", err);
    cm.msg.n_reals = FC_MSGMAP_N_REALS;
    ck_assert_int_eq(fc_params_from_msg(&cm.msg, &q, NULL, NULL, NULL, err, sizeof err), 0);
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

/* The plant takes a UAV's command from its telemetry (one datagram per step): for
 * fc_telemetry values that differ in every command field, including the negative zero,
 * a NaN, the largest step and the saturation flags, the command it gets encodes to the
 * same bytes as the one fc_command_to_msg makes (the batch's log record). */
START_TEST(command_from_telemetry_is_the_command_of_the_step)
{
    static const float values[] = {0.0f, -0.0f, 1.5e-39f, 12.25f, -0.7853982f, 3.4e38f};
    int c;
    for (c = 0; c < 12; ++c) {
        fc_telemetry t;
        fcswarm_telemetry_t lt;
        fcswarm_command_t direct, derived;
        uint8_t a[256], b[256];
        int na, nb;
        memset(&t, 0, sizeof t);
        t.step = c == 11 ? 0xffffffffu : (uint32_t)(1000 * c + 7);
        t.status = (fc_status)(c % 3);
        t.saturated = (uint32_t)(c % 16);
        t.cmd.thrust = values[c % 6];
        t.cmd.alpha = values[(c + 2) % 6];
        t.cmd.phi = c == 5 ? NAN : values[(c + 4) % 6];
        t.s.v[0] = 9.0f; /* fields the command does not carry */
        fc_telemetry_to_msg(&t, NULL, 100 + c, 10000 * (int64_t)c, &lt);
        fc_command_to_msg(&t, 100 + c, 10000 * (int64_t)c, &direct);
        fc_command_from_telemetry_msg(&lt, &derived);
        na = fcswarm_command_t_encode(a, 0, (int)sizeof a, &direct);
        nb = fcswarm_command_t_encode(b, 0, (int)sizeof b, &derived);
        ck_assert_int_gt(na, 0);
        ck_assert_int_eq(na, nb);
        ck_assert_msg(memcmp(a, b, (size_t)na) == 0, "case %d: the commands differ", c);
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
    tcase_add_test(tc, command_from_telemetry_is_the_command_of_the_step);
    tcase_add_test(tc, node_uses_the_message_of_the_previous_step_even_if_one_step_ahead_arrived);
    tcase_add_test(tc, node_keeps_hearing_its_neighbour_across_the_step_sign_change_and_wrap);
    suite_add_tcase(s, tc);
    return s;
}
