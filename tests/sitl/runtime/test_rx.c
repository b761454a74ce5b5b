/* fc_rx: the checked-decode layer gets every malformed class for every message type:
 * wrong fingerprints, every truncation, trailing bytes, huge and negative array counts
 * and string lengths, NaN/Inf in every value a process acts on, random mutations. A
 * valid message of each type (encoded by the generated encoder) passes and decodes to
 * the same bytes, so the field tables of fc_rx.c are the layout of lcmtypes/. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "runtime_test.h"

#include "fc_controller.h"
#include "fc_rx.h"

#include "fcswarm_command_t.h"
#include "fcswarm_hello_t.h"
#include "fcswarm_neighbour_t.h"
#include "fcswarm_node_config_t.h"
#include "fcswarm_ready_t.h"
#include "fcswarm_resend_t.h"
#include "fcswarm_run_info_t.h"
#include "fcswarm_sensors_t.h"
#include "fcswarm_shutdown_t.h"
#include "fcswarm_target_t.h"
#include "fcswarm_telemetry_t.h"
#include "fcswarm_truth_t.h"

#define MAXBUF 8192

/* One valid message of each type, with values that differ field to field. */
typedef struct {
    fcswarm_hello_t hello;
    fcswarm_ready_t ready;
    fcswarm_command_t command;
    fcswarm_telemetry_t telemetry;
    fcswarm_uav_truth_t uav[3];
    fcswarm_truth_t truth;
    int32_t ids[3], recv[2], send[2];
    int8_t roles[3];
    double weights[2];
    fcswarm_run_info_t run_info;
    fcswarm_shutdown_t shutdown;
    int32_t nbr_ids[FC_MAX_NEIGHBOURS];
    float nbr_w[FC_MAX_NEIGHBOURS];
    float reals[8];
    int64_t integers[4];
    int32_t outage_uav[2], outage_peer[2], crash_uav[1];
    int64_t outage_from[2], outage_to[2], crash_at[1], crash_restart[1];
    fcswarm_node_config_t config;
    fcswarm_sensors_t sensors;
    fcswarm_target_t target;
    fcswarm_neighbour_t neighbour;
    fcswarm_resend_t resend;
} samples;

static char k_status[] = "ok", k_name[] = "cubic", k_toml[] = "[run]\nname = \"cubic\"\n";

static void fill(float *f, int n, float base)
{
    int i;
    for (i = 0; i < n; ++i) {
        f[i] = base + 0.25f * (float)i;
    }
}

static void make_samples(samples *s)
{
    int i;
    memset(s, 0, sizeof *s);
    s->hello.utime = 0;
    s->hello.id = 3;
    s->ready.id = 3;
    s->ready.status = 0;
    s->command = (fcswarm_command_t){1000, 3, 7, 11.5f, 0.05f, -0.1f, 0, 1};
    s->telemetry.id = 3;
    s->telemetry.step = 7;
    fill(s->telemetry.s, 3, 0.5f);
    fill(s->telemetry.u_ach, 3, -1.5f);
    s->telemetry.thrust = 9.0f;
    s->telemetry.n_neighbours = 2;
    s->telemetry.neighbour_ids[0] = 1;
    s->telemetry.neighbour_ids[1] = 2;
    for (i = 0; i < 3; ++i) {
        s->uav[i].id = i + 1;
        s->uav[i].p[0] = 10.0 * i;
        s->uav[i].V = 20.0 + i;
        s->uav[i].is_leader = i == 0;
    }
    s->truth.utime = 70000;
    s->truth.step = 7;
    s->truth.t = 0.07;
    s->truth.n = 3;
    s->truth.uav = s->uav;
    s->truth.p0[1] = 100.0;
    for (i = 0; i < 3; ++i) {
        s->ids[i] = i + 1;
        s->roles[i] = (int8_t)(i == 0 ? 0 : 1);
    }
    s->recv[0] = 2;
    s->send[0] = 1;
    s->recv[1] = 3;
    s->send[1] = 2;
    s->weights[0] = 1.0;
    s->weights[1] = 0.5;
    s->run_info.status = k_status;
    s->run_info.scenario = k_name;
    s->run_info.seed = 42;
    s->run_info.dt = 0.01;
    s->run_info.duration = 60.0;
    s->run_info.n_uavs = 3;
    s->run_info.ids = s->ids;
    s->run_info.roles = s->roles;
    s->run_info.n_edges = 2;
    s->run_info.edge_receiver = s->recv;
    s->run_info.edge_sender = s->send;
    s->run_info.edge_weight = s->weights;
    s->run_info.mu_max[0] = 20.0;
    s->run_info.scenario_toml = k_toml;
    s->shutdown.utime = 60000000;
    s->shutdown.steps = 6000;
    s->shutdown.status = k_status;
    for (i = 0; i < FC_MAX_NEIGHBOURS; ++i) {
        s->nbr_ids[i] = i + 1;
        s->nbr_w[i] = 0.5f + (float)i;
    }
    s->config.id = 3;
    s->config.n_neighbours = 2;
    s->config.n_slots = FC_MAX_NEIGHBOURS;
    s->config.neighbour_ids = s->nbr_ids;
    s->config.neighbour_weights = s->nbr_w;
    /* the parameter arrays (in table order in a real config; any values here) and the
     * network model's arrays: every variable-length field of node_config_t in use */
    fill(s->reals, 8, 0.01f);
    s->config.n_reals = 8;
    s->config.reals = s->reals;
    s->integers[0] = 1;
    s->integers[3] = -7;
    s->config.n_integers = 4;
    s->config.integers = s->integers;
    s->config.net_loss_prob = 0.2;
    s->config.net_n_outages = 2;
    s->outage_uav[0] = 3;
    s->outage_peer[1] = 4;
    s->outage_from[0] = 100;
    s->outage_to[1] = 900;
    s->config.net_outage_uav = s->outage_uav;
    s->config.net_outage_peer = s->outage_peer;
    s->config.net_outage_from_step = s->outage_from;
    s->config.net_outage_to_step = s->outage_to;
    s->config.net_n_crashes = 1;
    s->crash_uav[0] = 5;
    s->crash_at[0] = 1000;
    s->crash_restart[0] = 1500;
    s->config.net_crash_uav = s->crash_uav;
    s->config.net_crash_at_step = s->crash_at;
    s->config.net_crash_restart_step = s->crash_restart;
    fill(s->config.q0, 3, 20.0f);
    s->config.timeout_s = 5.0;
    s->sensors = (fcswarm_sensors_t){70000, 3, 7, 0.07, {1, 2, 3}, {20, 0, 1}, 19.5f, 0.01f, 0.2f};
    s->target = (fcswarm_target_t){70000, 7, 0.07, {0, 100, 0}, {20, 0, 0}};
    s->resend = (fcswarm_resend_t){60000, 3, 5};
    s->neighbour.id = 2;
    s->neighbour.valid = 1;
    s->neighbour.step = 6;
    fill(s->neighbour.p_est, 3, 5.0f);
    fill(s->neighbour.e_q, 3, -0.125f);
}

/* Encodes a message of type t with the generated encoder; its length or -1. */
static int encode_msg(fc_msg_type t, const void *m, uint8_t *buf)
{
    switch (t) {
    case FC_MSG_HELLO: return fcswarm_hello_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_READY: return fcswarm_ready_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_COMMAND: return fcswarm_command_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_TELEMETRY: return fcswarm_telemetry_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_TRUTH: return fcswarm_truth_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_RUN_INFO: return fcswarm_run_info_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_SHUTDOWN: return fcswarm_shutdown_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_CONFIG: return fcswarm_node_config_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_SENSORS: return fcswarm_sensors_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_TARGET: return fcswarm_target_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_NEIGHBOUR: return fcswarm_neighbour_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_RESEND: return fcswarm_resend_t_encode(buf, 0, MAXBUF, m);
    case FC_MSG_COUNT: break;
    }
    return -1;
}

/* Encodes the sample of a type; its length. */
static size_t encode(const samples *s, fc_msg_type t, uint8_t *buf)
{
    const void *m[FC_MSG_COUNT] = {&s->hello,    &s->ready,    &s->command,   &s->telemetry,
                                   &s->truth,    &s->run_info, &s->shutdown,  &s->config,
                                   &s->sensors,  &s->target,   &s->neighbour, &s->resend};
    const int n = encode_msg(t, m[t], buf);
    ck_assert_int_gt(n, 8);
    return (size_t)n;
}

/* Room for a decoded message of any type. */
typedef union {
    fcswarm_hello_t hello;
    fcswarm_ready_t ready;
    fcswarm_command_t command;
    fcswarm_telemetry_t telemetry;
    fcswarm_truth_t truth;
    fcswarm_run_info_t run_info;
    fcswarm_shutdown_t shutdown;
    fcswarm_node_config_t config;
    fcswarm_sensors_t sensors;
    fcswarm_target_t target;
    fcswarm_neighbour_t neighbour;
    fcswarm_resend_t resend;
} any_msg;

static void put_be32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

START_TEST(valid_messages_pass_and_decode_to_the_same_bytes)
{
    static samples s;
    uint8_t buf[MAXBUF], again[MAXBUF];
    int t;
    make_samples(&s);
    for (t = 0; t < FC_MSG_COUNT; ++t) {
        const size_t n = encode(&s, (fc_msg_type)t, buf);
        fc_rx_counts c;
        any_msg m;
        memset(&c, 0, sizeof c);
        ck_assert_msg(fc_rx_check((fc_msg_type)t, buf, n) == FC_RX_OK, "%s", fc_msg_type_name((fc_msg_type)t));
        ck_assert_int_eq(fc_rx_decode((fc_msg_type)t, buf, n, &m, &c), FC_RX_OK);
        ck_assert_int_eq((int)c.accepted, 1);
        ck_assert_int_eq(encode_msg((fc_msg_type)t, &m, again), (int)n);
        ck_assert_mem_eq(buf, again, n);
        fc_rx_release((fc_msg_type)t, &m);
        if (fc_rx_fixed_size((fc_msg_type)t) > 0) {
            ck_assert_int_eq((int)fc_rx_fixed_size((fc_msg_type)t), (int)n);
        }
    }
    /* the types with arrays or strings have no fixed size */
    ck_assert_int_eq((int)fc_rx_fixed_size(FC_MSG_CONFIG), 0);
    ck_assert_int_eq((int)fc_rx_fixed_size(FC_MSG_TRUTH), 0);
}
END_TEST

START_TEST(every_truncation_trailing_byte_and_fingerprint_bit_is_refused)
{
    static samples s;
    uint8_t buf[MAXBUF];
    int t;
    make_samples(&s);
    for (t = 0; t < FC_MSG_COUNT; ++t) {
        const size_t n = encode(&s, (fc_msg_type)t, buf);
        size_t cut;
        int bit;
        for (cut = 0; cut < n; ++cut) {
            const fc_rx_reason r = fc_rx_check((fc_msg_type)t, buf, cut);
            ck_assert_msg(r == FC_RX_TRUNCATED || r == FC_RX_LENGTH, "%s cut at %zu: %s",
                          fc_msg_type_name((fc_msg_type)t), cut, fc_rx_reason_name(r));
        }
        buf[n] = 0;
        ck_assert_int_eq(fc_rx_check((fc_msg_type)t, buf, n + 1), FC_RX_TRAILING);
        for (bit = 0; bit < 64; ++bit) {
            buf[bit / 8] ^= (uint8_t)(1u << (bit % 8));
            ck_assert_int_eq(fc_rx_check((fc_msg_type)t, buf, n), FC_RX_FINGERPRINT);
            buf[bit / 8] ^= (uint8_t)(1u << (bit % 8));
        }
    }
}
END_TEST

/* Each array count or string length of the wire, at its offset in the sample, set to
 * the values that overflow the generated bounds check (and to -1 and one too many). */
START_TEST(huge_and_negative_counts_are_refused_before_any_decoder_runs)
{
    static samples s;
    static const uint32_t huge[] = {0x40000000u, 0x7ffffff0u, 0x7fffffffu, 0x80000000u, 0xffffffffu};
    uint8_t buf[MAXBUF], bad[MAXBUF];
    struct {
        fc_msg_type t;
        size_t off; /* of the int32 count / length */
    } counts[] = {
        {FC_MSG_CONFIG, 8 + 8 + 4 + 4 + 1 + 4 + 4}, /* n_slots */
        {FC_MSG_TRUTH, 8 + 8 + 4 + 8},               /* n */
        {FC_MSG_SHUTDOWN, 8 + 8 + 4},                /* status length */
        {FC_MSG_RUN_INFO, 8 + 8 + 1},                /* status length */
        {FC_MSG_RUN_INFO, 8 + 8 + 1 + 4 + sizeof k_status + 4 + sizeof k_name + 8 + 16}, /* n_uavs */
    };
    size_t i, h;
    make_samples(&s);
    for (i = 0; i < sizeof counts / sizeof counts[0]; ++i) {
        const size_t n = encode(&s, counts[i].t, buf);
        const uint32_t real = ((uint32_t)buf[counts[i].off] << 24) | ((uint32_t)buf[counts[i].off + 1] << 16) |
                              ((uint32_t)buf[counts[i].off + 2] << 8) | buf[counts[i].off + 3];
        fc_rx_counts c;
        any_msg m;
        ck_assert_msg(real > 0 && real < 64, "offset %zu of %s holds %u, not a count", counts[i].off,
                      fc_msg_type_name(counts[i].t), real);
        for (h = 0; h < sizeof huge / sizeof huge[0]; ++h) {
            memcpy(bad, buf, n);
            put_be32(bad + counts[i].off, huge[h]);
            memset(&c, 0, sizeof c);
            ck_assert_int_eq(fc_rx_decode(counts[i].t, bad, n, &m, &c), FC_RX_LENGTH);
            ck_assert_int_eq((int)c.rejected[FC_RX_LENGTH], 1);
            ck_assert_int_eq((int)c.accepted, 0);
        }
        memcpy(bad, buf, n);
        put_be32(bad + counts[i].off, real + 1); /* one element / byte more than is there */
        ck_assert_int_ne(fc_rx_check(counts[i].t, bad, n), FC_RX_OK);
        put_be32(bad + counts[i].off, real - 1); /* one fewer: the rest is misread */
        ck_assert_int_ne(fc_rx_check(counts[i].t, bad, n), FC_RX_OK);
    }
}
END_TEST

/* One float or double field of a sample. */
typedef struct {
    fc_msg_type t;
    float *f;
    double *d;
} value_ref;

/* Every float and double of the types a process acts on, set to NaN, +Inf, -Inf. */
START_TEST(nonfinite_values_are_refused_where_they_are_acted_upon)
{
    static samples s;
    uint8_t buf[MAXBUF];
    const float fbad[3] = {NAN, INFINITY, -INFINITY};
    int b;
    for (b = 0; b < 3; ++b) {
        value_ref v[64];
        int n = 0, i, j;
        make_samples(&s);
#define FLT(T, p) v[n++] = (value_ref){T, &(p), NULL}
#define DBL(T, p) v[n++] = (value_ref){T, NULL, &(p)}
        FLT(FC_MSG_COMMAND, s.command.thrust);
        FLT(FC_MSG_COMMAND, s.command.alpha);
        FLT(FC_MSG_COMMAND, s.command.phi);
        DBL(FC_MSG_SENSORS, s.sensors.t);
        for (j = 0; j < 3; ++j) {
            FLT(FC_MSG_SENSORS, s.sensors.p[j]);
            FLT(FC_MSG_SENSORS, s.sensors.q[j]);
            FLT(FC_MSG_TARGET, s.target.p[j]);
            FLT(FC_MSG_TARGET, s.target.q[j]);
            FLT(FC_MSG_NEIGHBOUR, s.neighbour.p_est[j]);
            FLT(FC_MSG_NEIGHBOUR, s.neighbour.q_est[j]);
            FLT(FC_MSG_NEIGHBOUR, s.neighbour.h[j]);
            FLT(FC_MSG_NEIGHBOUR, s.neighbour.h_dot[j]);
            FLT(FC_MSG_NEIGHBOUR, s.neighbour.e_p[j]);
            FLT(FC_MSG_NEIGHBOUR, s.neighbour.e_q[j]);
        }
        FLT(FC_MSG_SENSORS, s.sensors.airspeed);
        FLT(FC_MSG_SENSORS, s.sensors.theta);
        FLT(FC_MSG_SENSORS, s.sensors.psi);
        DBL(FC_MSG_TARGET, s.target.t);
        FLT(FC_MSG_CONFIG, s.config.target_weight);
        FLT(FC_MSG_CONFIG, s.nbr_w[FC_MAX_NEIGHBOURS - 1]);
        FLT(FC_MSG_CONFIG, s.reals[0]);
        FLT(FC_MSG_CONFIG, s.reals[7]);
        FLT(FC_MSG_CONFIG, s.config.q0[2]);
        DBL(FC_MSG_CONFIG, s.config.timeout_s);
        DBL(FC_MSG_CONFIG, s.config.net_loss_prob);
        ck_assert_int_le(n, 64);
        for (i = 0; i < n; ++i) {
            size_t len;
            float f0 = 0.0f;
            double d0 = 0.0;
            if (v[i].f != NULL) {
                f0 = *v[i].f;
                *v[i].f = fbad[b];
            } else {
                d0 = *v[i].d;
                *v[i].d = (double)fbad[b];
            }
            len = encode(&s, v[i].t, buf);
            ck_assert_msg(fc_rx_check(v[i].t, buf, len) == FC_RX_NONFINITE, "%s value %d = %g",
                          fc_msg_type_name(v[i].t), i, (double)fbad[b]);
            if (v[i].f != NULL) {
                *v[i].f = f0;
            } else {
                *v[i].d = d0;
            }
            len = encode(&s, v[i].t, buf);
            ck_assert_int_eq(fc_rx_check(v[i].t, buf, len), FC_RX_OK);
        }
#undef FLT
#undef DBL
        /* what is only recorded keeps what the firmware and the plant computed */
        s.telemetry.u[1] = fbad[b];
        ck_assert_int_eq(fc_rx_check(FC_MSG_TELEMETRY, buf, encode(&s, FC_MSG_TELEMETRY, buf)), FC_RX_OK);
        s.uav[2].lift = (double)fbad[b];
        ck_assert_int_eq(fc_rx_check(FC_MSG_TRUTH, buf, encode(&s, FC_MSG_TRUTH, buf)), FC_RX_OK);
    }
}
END_TEST

/* Random byte changes, insertions and cuts of every valid message (fixed seed): the check
 * never accepts what the generated decoder would not decode to the same length. */
START_TEST(random_mutations_never_reach_a_decoder_that_disagrees)
{
    static samples s;
    uint8_t buf[MAXBUF], bad[MAXBUF];
    unsigned seed = 12345u;
    long accepted = 0, refused = 0;
    int t, trial;
    make_samples(&s);
    for (t = 0; t < FC_MSG_COUNT; ++t) {
        const size_t n = encode(&s, (fc_msg_type)t, buf);
        for (trial = 0; trial < 5000; ++trial) {
            size_t len = n, k, changes;
            fc_rx_counts c;
            any_msg m;
            memcpy(bad, buf, n);
            seed = seed * 1103515245u + 12345u;
            changes = 1 + (seed >> 16) % 4;
            for (k = 0; k < changes; ++k) {
                seed = seed * 1103515245u + 12345u;
                /* past the fingerprint most of the time, so that the layout is what is hit */
                bad[8 + (seed >> 8) % (n - 8)] = (uint8_t)(seed >> 24);
            }
            seed = seed * 1103515245u + 12345u;
            if ((seed >> 16) % 3 == 0) {
                len = (seed >> 4) % (n + 16);
            }
            memset(&c, 0, sizeof c);
            if (fc_rx_decode((fc_msg_type)t, bad, len, &m, &c) == FC_RX_OK) {
                ++accepted;
                fc_rx_release((fc_msg_type)t, &m);
            } else {
                ++refused;
                /* rejected[FC_RX_LENGTH] would also count a walk/decoder disagreement; a
                 * disagreement is a LENGTH result of fc_rx_decode where fc_rx_check says OK */
                ck_assert_int_ne(fc_rx_check((fc_msg_type)t, bad, len), FC_RX_OK);
            }
            ck_assert_int_eq((int)(c.accepted + fc_rx_total_rejected(&c)), 1);
        }
    }
    /* both outcomes happened: the mutations hit values and layout */
    ck_assert_int_gt(accepted, 0);
    ck_assert_int_gt(refused, 0);
}
END_TEST

START_TEST(channels_of_the_run_map_to_their_types)
{
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_CMD"), FC_MSG_COMMAND);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_TRUTH"), FC_MSG_TRUTH);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_SHUTDOWN"), FC_MSG_SHUTDOWN);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_SENSORS_3"), FC_MSG_SENSORS);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_NBR_511"), FC_MSG_NEIGHBOUR);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_NBR_65535"), FC_MSG_NEIGHBOUR);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_CONFIG_12"), FC_MSG_CONFIG);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_NBR_65536"), -1); /* no such UAV on a bus */
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_NBR_0"), -1);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_NBR_01"), -1);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_NBR_3x"), -1);
    ck_assert_int_eq(fc_rx_type_of_channel("FCS_CMDX"), -1);
    ck_assert_int_eq(fc_rx_type_of_channel(""), -1);
}
END_TEST

START_TEST(the_exit_line_names_every_reason)
{
    fc_rx_counts c;
    char line[512];
    memset(&c, 0, sizeof c);
    c.accepted = 5;
    fc_rx_count(&c, FC_RX_FINGERPRINT);
    fc_rx_reject(&c, FC_RX_STEP);
    fc_rx_format(&c, line, sizeof line);
    ck_assert_str_eq(line, "rx accepted=4 rejected=2 fingerprint=1 truncated=0 trailing=0 length=0 "
                           "nonfinite=0 step=1 id=0 channel=0 notag=0 badtag=0");
}
END_TEST

Suite *rx_suite(void)
{
    Suite *s = suite_create("rx");
    TCase *tc = tcase_create("checked_decode");
    tcase_add_test(tc, valid_messages_pass_and_decode_to_the_same_bytes);
    tcase_add_test(tc, every_truncation_trailing_byte_and_fingerprint_bit_is_refused);
    tcase_add_test(tc, huge_and_negative_counts_are_refused_before_any_decoder_runs);
    tcase_add_test(tc, nonfinite_values_are_refused_where_they_are_acted_upon);
    tcase_add_test(tc, random_mutations_never_reach_a_decoder_that_disagrees);
    tcase_add_test(tc, channels_of_the_run_map_to_their_types);
    tcase_add_test(tc, the_exit_line_names_every_reason);
    suite_add_tcase(s, tc);
    return s;
}
