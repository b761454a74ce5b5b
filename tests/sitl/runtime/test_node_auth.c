/* fc_node's authentication of the neighbour link (fc_node_set_key, fc_node_compute's
 * signature, fc_node_verify_neighbour): what the node process and the batch both run. */
#include <string.h>

#include "fc_node.h"
#include "runtime_test.h"

static const uint8_t k_master[FC_AUTH_KEY_BYTES] = {
    0x10, 0x21, 0x32, 0x43, 0x54, 0x65, 0x76, 0x87, 0x98, 0xa9, 0xba, 0xcb, 0xdc, 0xed, 0xfe, 0x0f,
    0x01, 0x12, 0x23, 0x34, 0x45, 0x56, 0x67, 0x78, 0x89, 0x9a, 0xab, 0xbc, 0xcd, 0xde, 0xef, 0xf0};

/* A follower id with the given neighbours, default parameters, keyed with master
 * (NULL: no authentication). */
static void node_keyed(fc_node *n, uint16_t id, const uint16_t *nbrs, int k, const uint8_t *master)
{
    fc_controller_params p;
    fc_vec3 z = {{0.0f, 0.0f, 0.0f}};
    int j;
    fc_controller_default_params(&p);
    p.id = id;
    p.role = FC_ROLE_FOLLOWER;
    p.formation.radius = 0.0f;
    p.formation.height = 0.0f;
    p.n_neighbours = k;
    for (j = 0; j < k; ++j) {
        p.neighbour_ids[j] = nbrs[j];
        p.neighbour_weights[j] = 1.0f;
    }
    ck_assert_int_eq(fc_node_init(n, &p, z, z), FC_OK);
    if (master != NULL) ck_assert_int_eq(fc_node_set_key(n, master), 0);
}

static fcswarm_sensors_t sensors_of(int32_t id, int32_t step, const fc_node *n)
{
    fcswarm_sensors_t s;
    memset(&s, 0, sizeof s);
    s.id = id;
    s.step = step;
    s.utime = fc_node_time_us(n, (uint32_t)step);
    s.p[0] = 3.0f;
    s.q[1] = 20.0f;
    s.airspeed = 20.0f;
    return s;
}

/* The neighbour message node n sends at step k. */
static fcswarm_neighbour_t sent(fc_node *n, int32_t k)
{
    fcswarm_sensors_t s = sensors_of(n->id, k, n);
    fcswarm_neighbour_t nb;
    fcswarm_telemetry_t tel;
    fcswarm_command_t cmd;
    fc_node_compute(n, &s, NULL, &nb, &tel, &cmd);
    return nb;
}

START_TEST(node_accepts_its_neighbours_signature_and_refuses_every_change)
{
    static fc_node a, b, other;
    const uint16_t a_hears[1] = {1u}, b_hears[2] = {2u, 3u};
    uint8_t other_master[FC_AUTH_KEY_BYTES];
    fcswarm_neighbour_t m, x;
    fcswarm_sensors_t s;
    fcswarm_telemetry_t tel;
    fcswarm_neighbour_t nb;
    fcswarm_command_t cmd;
    int64_t now;
    int i;
    node_keyed(&a, 2u, a_hears, 1, k_master);
    node_keyed(&b, 1u, b_hears, 2, k_master);
    m = sent(&a, 5);
    now = fc_node_time_us(&b, 5u);
    ck_assert_int_eq(m.epoch, 1);
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &m, now), FC_AUTH_OK);
    ck_assert_int_eq(fc_node_put_neighbour(&b, &m), 0);
    /* every field the tag covers */
    for (i = 0; i < 11; ++i) {
        x = m;
        switch (i) {
        case 0: x.p_est[2] += 1.0f; break;
        case 1: x.q_est[0] = -x.q_est[0] + 0.5f; break;
        case 2: x.h[1] += 1e-3f; break;
        case 3: x.h_dot[2] += 1.0f; break;
        case 4: x.e_p[0] += 1.0f; break;
        case 5: x.e_q[1] += 1.0f; break;
        case 6: x.step += 1; break;
        case 7: x.utime += 1; break;
        case 8: x.epoch += 1; break;
        case 9: x.valid = (int8_t)(1 - x.valid); break;
        case 10: x.tag[15] = (int8_t)(x.tag[15] ^ 1); break;
        }
        ck_assert_msg(fc_node_verify_neighbour(&b, &x, now) == FC_AUTH_BAD_TAG, "change %d accepted", i);
    }
    x = m;
    x.id = 3; /* another neighbour's name, 2's tag */
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &x, now), FC_AUTH_BAD_TAG);
    x.id = 9; /* nobody b hears */
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &x, now), FC_AUTH_UNKNOWN_SENDER);
    x = m;
    x.valid = 2; /* not a value fc_wire.h packs */
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &x, now), FC_AUTH_MALFORMED);
    x.valid = m.valid;
    x.id = 65536 + 2; /* narrowed to 2 by the firmware's uint16 */
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &x, now), FC_AUTH_MALFORMED);
    /* the same message again while stored: a resend, not counted; a stranger's key */
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &m, now), FC_AUTH_OK);
    ck_assert_uint_eq(b.duplicates, 1u);
    memcpy(other_master, k_master, sizeof other_master);
    other_master[0] ^= 0x80u;
    node_keyed(&other, 2u, a_hears, 1, other_master);
    x = sent(&other, 6);
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &x, now), FC_AUTH_BAD_TAG);
    /* a valid message far from the receiver's time */
    x = sent(&a, 6);
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &x, fc_node_time_us(&b, 6u + FC_NODE_AUTH_SKEW_STEPS + 1u)),
                     FC_AUTH_STALE);
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &x, now), FC_AUTH_OK);
    /* verified but never stored (the node dropped it), then again: a replay */
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &x, now), FC_AUTH_REPLAY);
    /* the counts reach the telemetry */
    s = sensors_of(1, 7, &b);
    fc_node_compute(&b, &s, NULL, &nb, &tel, &cmd);
    ck_assert_int_eq(tel.auth_on, 1);
    ck_assert_int_eq(tel.auth_bad_tag, 13);
    ck_assert_int_eq(tel.auth_unknown_sender, 1);
    ck_assert_int_eq(tel.auth_malformed, 2);
    ck_assert_int_eq(tel.auth_stale, 1);
    ck_assert_int_eq(tel.auth_replay, 1);
    ck_assert_int_eq(tel.auth_old_epoch, 0);
    ck_assert_uint_eq(b.auth.rejected[FC_AUTH_OK], 2u);
}
END_TEST

START_TEST(node_accepts_a_rebooted_neighbour_and_not_its_old_boot)
{
    static fc_node a, b;
    const uint16_t a_hears[1] = {1u}, b_hears[1] = {2u};
    fcswarm_neighbour_t old, fresh, before;
    fcswarm_sensors_t s;
    node_keyed(&a, 2u, a_hears, 1, k_master);
    node_keyed(&b, 1u, b_hears, 1, k_master);
    before = sent(&a, 40);
    old = sent(&a, 49);
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &old, fc_node_time_us(&b, 49u)), FC_AUTH_OK);
    s = sensors_of(2, 50, &a);
    ck_assert_int_eq(fc_node_restart(&a, &s), FC_OK); /* boots again at step 50 */
    fresh = sent(&a, 50);
    ck_assert_int_eq(fresh.epoch, 51);
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &fresh, fc_node_time_us(&b, 50u)), FC_AUTH_OK);
    /* a recorded message of the earlier boot, never seen (inside the window) */
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &before, fc_node_time_us(&b, 50u)), FC_AUTH_OLD_EPOCH);
    /* the receiver reboots too: its windows are empty, the old boot's message is too old */
    s = sensors_of(1, 200, &b);
    ck_assert_int_eq(fc_node_restart(&b, &s), FC_OK);
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &old, fc_node_time_us(&b, 200u)), FC_AUTH_STALE);
}
END_TEST

START_TEST(node_without_a_key_signs_nothing_and_takes_everything)
{
    static fc_node a, b;
    const uint16_t a_hears[1] = {1u}, b_hears[1] = {2u};
    fcswarm_neighbour_t m;
    int i, any = 0;
    node_keyed(&a, 2u, a_hears, 1, NULL);
    node_keyed(&b, 1u, b_hears, 1, NULL);
    m = sent(&a, 3);
    for (i = 0; i < FC_AUTH_TAG_BYTES; ++i) any |= m.tag[i];
    ck_assert_int_eq(any | m.epoch, 0);
    m.p_est[0] += 100.0f;
    ck_assert_int_eq(fc_node_verify_neighbour(&b, &m, 0), FC_AUTH_OK);
    ck_assert_int_eq(fc_node_set_key(&b, NULL), -1);
    ck_assert(!b.auth_on);
}
END_TEST

Suite *node_auth_suite(void)
{
    Suite *s = suite_create("node_auth");
    TCase *tc = tcase_create("auth");
    tcase_add_test(tc, node_accepts_its_neighbours_signature_and_refuses_every_change);
    tcase_add_test(tc, node_accepts_a_rebooted_neighbour_and_not_its_old_boot);
    tcase_add_test(tc, node_without_a_key_signs_nothing_and_takes_everything);
    suite_add_tcase(s, tc);
    return s;
}
