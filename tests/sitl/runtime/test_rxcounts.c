/* fc_node_count_rx (sitl/common/fc_node.h): the neighbour datagrams a node process's checked
 * decode refused reach its telemetry by reason (telemetry_t auth_wrong_fingerprint ..
 * auth_wrong_sender), with or without a key, across a restart; other reasons do not. */
#include <string.h>

#include "fc_node.h"
#include "runtime_test.h"

static void node_of(fc_node *n)
{
    fc_controller_params p;
    fc_vec3 z = {{0.0f, 0.0f, 0.0f}};
    fc_controller_default_params(&p);
    p.id = 4;
    p.role = FC_ROLE_FOLLOWER;
    p.n_neighbours = 1;
    p.neighbour_ids[0] = 1;
    p.neighbour_weights[0] = 1.0f;
    ck_assert_int_eq(fc_node_init(n, &p, z, z), FC_OK);
}

static fcswarm_telemetry_t step(fc_node *n, int32_t k)
{
    fcswarm_sensors_t s;
    fcswarm_neighbour_t nb;
    fcswarm_telemetry_t tel;
    fcswarm_command_t cmd;
    memset(&s, 0, sizeof s);
    s.id = n->id;
    s.step = k;
    s.utime = fc_node_time_us(n, (uint32_t)k);
    s.airspeed = 20.0f;
    s.q[0] = 20.0f;
    fc_node_compute(n, &s, NULL, &nb, &tel, &cmd);
    return tel;
}

START_TEST(refusals_by_reason_reach_the_telemetry)
{
    static fc_node n;
    fcswarm_telemetry_t tel;
    fcswarm_sensors_t s;
    int i;
    node_of(&n);
    tel = step(&n, 0);
    ck_assert_int_eq(tel.auth_wrong_fingerprint + tel.auth_nonfinite + tel.auth_truncated + tel.auth_trailing +
                         tel.auth_bad_length + tel.auth_wrong_sender,
                     0);
    for (i = 0; i < 1; ++i) fc_node_count_rx(&n, FC_RX_FINGERPRINT);
    for (i = 0; i < 2; ++i) fc_node_count_rx(&n, FC_RX_NONFINITE);
    for (i = 0; i < 3; ++i) fc_node_count_rx(&n, FC_RX_TRUNCATED);
    for (i = 0; i < 4; ++i) fc_node_count_rx(&n, FC_RX_TRAILING);
    for (i = 0; i < 5; ++i) fc_node_count_rx(&n, FC_RX_LENGTH);
    for (i = 0; i < 6; ++i) fc_node_count_rx(&n, FC_RX_ID);
    /* not neighbour-datagram refusals of the decode: ignored */
    fc_node_count_rx(&n, FC_RX_OK);
    fc_node_count_rx(&n, FC_RX_STEP);
    fc_node_count_rx(&n, FC_RX_CHANNEL);
    fc_node_count_rx(&n, FC_RX_REASONS);
    fc_node_count_rx(&n, -1);
    tel = step(&n, 1);
    ck_assert_int_eq(tel.auth_on, 0); /* no key: the decode's counts all the same */
    ck_assert_int_eq(tel.auth_wrong_fingerprint, 1);
    ck_assert_int_eq(tel.auth_nonfinite, 2);
    ck_assert_int_eq(tel.auth_truncated, 3);
    ck_assert_int_eq(tel.auth_trailing, 4);
    ck_assert_int_eq(tel.auth_bad_length, 5);
    ck_assert_int_eq(tel.auth_wrong_sender, 6);
    ck_assert_int_eq(tel.auth_bad_tag + tel.auth_malformed + tel.auth_replay, 0);
    /* a restart (the batch's crash model) keeps them, as the auth_* totals */
    memset(&s, 0, sizeof s);
    s.id = n.id;
    s.step = 2;
    s.utime = fc_node_time_us(&n, 2u);
    s.airspeed = 20.0f;
    s.q[0] = 20.0f;
    ck_assert_int_eq(fc_node_restart(&n, &s), FC_OK);
    tel = step(&n, 2);
    ck_assert_int_eq(tel.auth_wrong_sender, 6);
    /* saturates at 2^31 - 1 in telemetry, never wraps */
    n.rx_refused[FC_RX_LENGTH] = UINT32_MAX - 1u;
    fc_node_count_rx(&n, FC_RX_LENGTH);
    fc_node_count_rx(&n, FC_RX_LENGTH);
    ck_assert_uint_eq(n.rx_refused[FC_RX_LENGTH], UINT32_MAX);
    tel = step(&n, 3);
    ck_assert_int_eq(tel.auth_bad_length, INT32_MAX);
}
END_TEST

Suite *rxcounts_suite(void)
{
    Suite *s = suite_create("rxcounts");
    TCase *tc = tcase_create("node");
    tcase_add_test(tc, refusals_by_reason_reach_the_telemetry);
    suite_add_tcase(s, tc);
    return s;
}
