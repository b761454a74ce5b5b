/* fc_netmodel: the radio of [network] (loss, bursts, latency, outages, crashes), decided
 * from counters only, and fc_node's use of it. Statistical checks use tolerances derived
 * from the binomial / geometric variance of the sample (5 standard deviations). */
#include <math.h>
#include <string.h>

#include "runtime_test.h"

#include "fc_netmodel.h"
#include "fc_node.h"

static fc_netmodel model(double loss, double burst, double delay, double jitter)
{
    fc_netmodel m;
    fc_netmodel_ideal(&m);
    m.seed = 7u;
    m.loss_prob = loss;
    m.burst_steps = burst;
    m.delay_steps = delay;
    m.jitter_steps = jitter;
    return m;
}

START_TEST(uniform_is_a_function_of_its_counters)
{
    const double u = fc_net_uniform(7u, 1, 2, 100, 1u);
    ck_assert(u >= 0.0 && u < 1.0);
    ck_assert(fc_net_uniform(7u, 1, 2, 100, 1u) == u);
    /* every counter matters */
    ck_assert(fc_net_uniform(8u, 1, 2, 100, 1u) != u);
    ck_assert(fc_net_uniform(7u, 2, 1, 100, 1u) != u);
    ck_assert(fc_net_uniform(7u, 1, 3, 100, 1u) != u);
    ck_assert(fc_net_uniform(7u, 1, 2, 101, 1u) != u);
    ck_assert(fc_net_uniform(7u, 1, 2, 100, 2u) != u);
}
END_TEST

START_TEST(ideal_network_delivers_everything_at_the_next_step)
{
    fc_netmodel m;
    int64_t s, d;
    fc_netmodel_ideal(&m);
    for (s = 0; s < 1000; ++s) {
        ck_assert_int_eq(fc_net_decide(&m, NULL, 3, 4, s, &d), FC_NET_DELIVERED);
        ck_assert_int_eq(d, s + 1);
    }
}
END_TEST

START_TEST(independent_losses_have_the_set_rate)
{
    const fc_netmodel m = model(0.2, 0.0, 0.0, 0.0);
    const int n = 200000;
    int lost = 0, s;
    int64_t d;
    double frac, sigma;
    for (s = 0; s < n; ++s) {
        lost += fc_net_decide(&m, NULL, 1, 2, s, &d) == FC_NET_LOST_RANDOM;
    }
    frac = (double)lost / n;
    sigma = sqrt(0.2 * 0.8 / n); /* binomial */
    ck_assert_msg(fabs(frac - 0.2) < 5.0 * sigma, "loss fraction %g, set 0.2 (5 sigma = %g)", frac, 5.0 * sigma);
}
END_TEST

START_TEST(bursts_have_the_set_rate_and_mean_length)
{
    /* pi = 0.2, mean bad run L = 5 steps: r = 0.2, p = r pi / (1 - pi) = 0.05 */
    const double pi = 0.2, len = 5.0, r = 1.0 / len, p = r * pi / (1.0 - pi);
    fc_netmodel m = model(pi, len, 0.0, 0.0);
    fc_net_link link = {-1, 0};
    const int n = 400000;
    int lost = 0, runs = 0, run = 0, s;
    long run_total = 0;
    int64_t d;
    double frac, sigma, mean, sigma_mean, rho;
    for (s = 0; s < n; ++s) {
        const int bad = fc_net_decide(&m, &link, 1, 2, s, &d) == FC_NET_LOST_RANDOM;
        lost += bad;
        if (bad) {
            ++run;
        } else if (run > 0) {
            run_total += run;
            ++runs;
            run = 0;
        }
    }
    frac = (double)lost / n;
    /* a two-state chain: lag-1 correlation rho = 1 - p - r inflates the variance of the
     * mean by (1 + rho) / (1 - rho) */
    rho = 1.0 - p - r;
    sigma = sqrt(pi * (1.0 - pi) / n * (1.0 + rho) / (1.0 - rho));
    ck_assert_msg(fabs(frac - pi) < 5.0 * sigma, "loss fraction %g, set %g (5 sigma = %g)", frac, pi, 5.0 * sigma);
    /* runs are geometric with mean 1/r, variance (1 - r)/r^2 */
    mean = (double)run_total / runs;
    sigma_mean = sqrt((1.0 - r) / (r * r) / runs);
    ck_assert_msg(fabs(mean - len) < 5.0 * sigma_mean, "mean burst %g steps, set %g (5 sigma = %g)", mean, len,
                  5.0 * sigma_mean);
    /* the cache only saves work: deciding backwards (no usable cache) gives the same */
    for (s = 1000; s >= 900; --s) {
        fc_net_link fresh = {-1, 0};
        ck_assert_int_eq(fc_net_decide(&m, &fresh, 1, 2, s, &d), fc_net_decide(&m, NULL, 1, 2, s, &d));
    }
}
END_TEST

START_TEST(latency_is_delay_plus_jitter_rounded_up_and_reorders)
{
    /* 5 steps + U[0, 2) steps: lag 6 for u in (0, 0.5], 7 for u in (0.5, 1) */
    const fc_netmodel m = model(0.0, 0.0, 5.0, 2.0);
    const int n = 20000;
    int count[9] = {0}, reordered = 0, s;
    int64_t d, prev = -1;
    double sigma;
    for (s = 0; s < n; ++s) {
        ck_assert_int_eq(fc_net_decide(&m, NULL, 1, 2, s, &d), FC_NET_DELIVERED);
        ck_assert_msg(d - s >= 5 && d - s <= 7, "lag %d", (int)(d - s));
        ++count[d - s];
        reordered += d < prev; /* a later message overtook the one before */
        prev = d > prev ? d : prev;
    }
    sigma = sqrt(0.25 / n);
    ck_assert_msg(fabs((double)count[6] / n - 0.5) < 5.0 * sigma, "lag 6: %d of %d", count[6], n);
    ck_assert_msg(fabs((double)count[7] / n - 0.5) < 5.0 * sigma, "lag 7: %d of %d", count[7], n);
    /* lags of 6 and 7 steps cannot reorder; with 4 steps of jitter (lags 6..9) a
     * message overtakes its predecessor when their lags differ by 2 or more: (8, 6),
     * (9, 6), (9, 7) of the 16 equally likely pairs, 3/16 of the messages at least */
    ck_assert_int_eq(reordered, 0);
    {
        const fc_netmodel wide = model(0.0, 0.0, 5.0, 4.0);
        prev = -1;
        for (s = 0; s < n; ++s) {
            (void)fc_net_decide(&wide, NULL, 1, 2, s, &d);
            reordered += d < prev;
            prev = d > prev ? d : prev;
        }
        ck_assert_msg(reordered > n / 10, "%d of %d messages overtook another", reordered, n);
    }
    {
        /* an exact number of steps is not rounded up (0.05 / 0.01 = 5.000000000000001) */
        const fc_netmodel exact = model(0.0, 0.0, 0.05 / 0.01, 0.0);
        ck_assert_int_eq(fc_net_decide(&exact, NULL, 1, 2, 10, &d), FC_NET_DELIVERED);
        ck_assert_int_eq(d, 15);
    }
}
END_TEST

START_TEST(outages_cut_their_links_for_their_interval)
{
    fc_netmodel m = model(0.0, 0.0, 0.0, 0.0);
    int64_t d;
    m.n_outages = 2;
    m.outage_uav[0] = 3; /* every link of 3, steps 100..199 */
    m.outage_peer[0] = 0;
    m.outage_from[0] = 100;
    m.outage_to[0] = 200;
    m.outage_uav[1] = 1; /* 1 -> 2 only, steps 500..599 */
    m.outage_peer[1] = 2;
    m.outage_from[1] = 500;
    m.outage_to[1] = 600;
    ck_assert_int_eq(fc_net_decide(&m, NULL, 3, 4, 99, &d), FC_NET_DELIVERED);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 3, 4, 100, &d), FC_NET_LOST_OUTAGE);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 4, 3, 150, &d), FC_NET_LOST_OUTAGE);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 3, 4, 199, &d), FC_NET_LOST_OUTAGE);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 3, 4, 200, &d), FC_NET_DELIVERED);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 1, 2, 550, &d), FC_NET_LOST_OUTAGE);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 2, 1, 550, &d), FC_NET_DELIVERED); /* the other direction */
    ck_assert_int_eq(fc_net_decide(&m, NULL, 1, 4, 550, &d), FC_NET_DELIVERED);
}
END_TEST

START_TEST(crashed_uavs_neither_send_nor_hear)
{
    fc_netmodel m = model(0.0, 0.0, 3.0, 0.0); /* lag 3 */
    int64_t d;
    m.n_crashes = 1;
    m.crash_uav[0] = 5;
    m.crash_at[0] = 100;
    m.crash_restart[0] = 150;
    ck_assert(!fc_net_down(&m, 5, 99) && fc_net_down(&m, 5, 100) && fc_net_down(&m, 5, 149) && !fc_net_down(&m, 5, 150));
    ck_assert(!fc_net_down(&m, 4, 120));
    ck_assert_int_eq(fc_net_start_step(&m, 5, 149), 0);
    ck_assert_int_eq(fc_net_start_step(&m, 5, 150), 150);
    ck_assert_int_eq(fc_net_start_step(&m, 5, 400), 150);
    /* sender */
    ck_assert_int_eq(fc_net_decide(&m, NULL, 5, 4, 120, &d), FC_NET_LOST_CRASH);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 5, 4, 150, &d), FC_NET_DELIVERED);
    /* receiver: due before the crash, due during it (sent before), sent during, sent
     * just before the restart (due after it), sent at the restart */
    ck_assert_int_eq(fc_net_decide(&m, NULL, 4, 5, 96, &d), FC_NET_DELIVERED);
    ck_assert_int_eq(d, 99);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 4, 5, 97, &d), FC_NET_LOST_CRASH);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 4, 5, 120, &d), FC_NET_LOST_CRASH);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 4, 5, 149, &d), FC_NET_LOST_CRASH);
    ck_assert_int_eq(fc_net_decide(&m, NULL, 4, 5, 150, &d), FC_NET_DELIVERED);
}
END_TEST

START_TEST(model_travels_in_the_config_message)
{
    fc_netmodel m = model(0.25, 4.0, 5.5, 1.5), back;
    fcswarm_node_config_t msg;
    char err[128];
    m.seed = 0x8000000000000001ull;
    m.n_outages = 1;
    m.outage_uav[0] = 3;
    m.outage_peer[0] = 4;
    m.outage_from[0] = 10;
    m.outage_to[0] = 20;
    m.n_crashes = 1;
    m.crash_uav[0] = 5;
    m.crash_at[0] = 30;
    m.crash_restart[0] = 40;
    memset(&msg, 0, sizeof msg);
    fc_netmodel_to_msg(&m, &msg);
    ck_assert_int_eq(fc_netmodel_from_msg(&msg, &back, err, sizeof err), 0);
    ck_assert(memcmp(&m, &back, sizeof m) == 0);
    msg.net_loss_prob = 1.5;
    ck_assert_int_eq(fc_netmodel_from_msg(&msg, &back, err, sizeof err), -1);
    ck_assert_msg(strstr(err, "net_loss_prob") != NULL, "%s", err);
    msg.net_loss_prob = 0.25;
    msg.net_n_crashes = FC_NET_MAX_CRASHES + 1;
    ck_assert_int_eq(fc_netmodel_from_msg(&msg, &back, err, sizeof err), -1);
    msg.net_n_crashes = 1;
    msg.net_delay_steps = FC_NET_MAX_LATENCY_STEPS + 1.0;
    ck_assert_int_eq(fc_netmodel_from_msg(&msg, &back, err, sizeof err), -1);
}
END_TEST

/* A follower with neighbours 2 and 3, default parameters. */
static void node_with_neighbours(fc_node *n)
{
    fc_controller_params p;
    fc_vec3 z = {{0.0f, 0.0f, 0.0f}};
    fc_controller_default_params(&p);
    p.id = 1u;
    p.role = FC_ROLE_FOLLOWER;
    p.formation.radius = 0.0f;
    p.formation.height = 0.0f;
    p.n_neighbours = 2;
    p.neighbour_ids[0] = 2u;
    p.neighbour_ids[1] = 3u;
    p.neighbour_weights[0] = 1.0f;
    p.neighbour_weights[1] = 1.0f;
    p.max_neighbour_age = 20u;
    ck_assert_int_eq(fc_node_init(n, &p, z, z), FC_OK);
}

static fcswarm_neighbour_t nbr_msg(int32_t id, int32_t step)
{
    fcswarm_neighbour_t m;
    memset(&m, 0, sizeof m);
    m.id = id;
    m.step = step;
    m.valid = 1;              /* a sender's regular message (fc_neighbour_msg.valid) */
    m.p_est[0] = (float)step; /* tells the messages apart */
    return m;
}

static fcswarm_sensors_t sensors_at(int32_t step)
{
    fcswarm_sensors_t s;
    memset(&s, 0, sizeof s);
    s.step = step;
    s.q[1] = 20.0f;
    s.airspeed = 20.0f;
    return s;
}

START_TEST(node_uses_what_the_model_delivered_by_each_step)
{
    static fc_node n;
    fc_netmodel m = model(0.0, 0.0, 3.0, 0.0); /* lag 3 */
    fcswarm_neighbour_t out;
    fcswarm_telemetry_t tel;
    fcswarm_command_t cmd;
    fcswarm_sensors_t s;
    int32_t k;
    node_with_neighbours(&n);
    m.n_outages = 1;
    m.outage_uav[0] = 3; /* 3 -> 1 down for steps 5..9 */
    m.outage_peer[0] = 1;
    m.outage_from[0] = 5;
    m.outage_to[0] = 10;
    fc_node_set_network(&n, &m);
    /* every message of steps 0..11 arrives at once, newest first: order must not matter */
    for (k = 11; k >= 0; --k) {
        fcswarm_neighbour_t a = nbr_msg(2, k), b = nbr_msg(3, k);
        ck_assert_int_eq(fc_node_put_neighbour(&n, &a), 0);
        ck_assert_int_eq(fc_node_put_neighbour(&n, &b), 1);
    }
    /* a lost message is still received (the lockstep waits for the transport) */
    ck_assert(fc_node_has_neighbour(&n, 1, 7));
    ck_assert_uint_eq(n.stats[1].lost_outage, 5u);
    ck_assert_uint_eq(n.stats[0].received, 12u);
    for (k = 0; k <= 14; ++k) {
        s = sensors_at(k);
        fc_node_compute(&n, &s, NULL, &out, &tel, &cmd);
        /* neighbour 2: step k - 3 (none before step 3); neighbour 3: the same except
         * that steps 5..9 never arrive, so 4 stays the newest until step 13 brings 10 */
        if (k < 3) {
            ck_assert_int_eq(tel.step_used, 0);
            continue;
        }
        ck_assert_int_eq(tel.step_used, 2);
        ck_assert_int_eq(tel.neighbour_age[0], 3);
        ck_assert_int_eq(tel.neighbour_age[1], k >= 8 && k < 13 ? k - 4 : 3);
    }
}
END_TEST

/* The node's per-link counters of telemetry_t (link_*) against the model's own decisions:
 * each message counted once, received or lost, and as reordered when a newer message of
 * the link was due no later than it (so it is never used). Jitter of 4 steps reorders often. */
START_TEST(per_link_counters_match_the_models_decisions)
{
    enum { STEPS = 300, LAG_MAX = 7 };
    static fc_node n;
    fc_netmodel m = model(0.2, 0.0, 3.0, 4.0);
    fcswarm_neighbour_t out;
    fcswarm_telemetry_t tel;
    fcswarm_command_t cmd;
    fcswarm_sensors_t sen;
    int64_t due[2][STEPS];
    int32_t k, s2;
    int j;
    node_with_neighbours(&n);
    fc_node_set_network(&n, &m);
    for (k = 0; k < STEPS; ++k) {
        for (j = 0; j < 2; ++j) {
            fcswarm_neighbour_t a = nbr_msg(2 + j, k);
            ck_assert_int_eq(fc_node_put_neighbour(&n, &a), j);
        }
        sen = sensors_at(k);
        fc_node_compute(&n, &sen, NULL, &out, &tel, &cmd);
    }
    for (j = 0; j < 2; ++j) {
        fc_net_link link = {-1, 0};
        long received = 0, lost = 0, reordered = 0;
        for (k = 0; k < STEPS; ++k) {
            int64_t d;
            fc_net_fate f = fc_net_decide(&m, &link, 2 + j, 1, k, &d);
            due[j][k] = f == FC_NET_DELIVERED ? d : -1;
        }
        /* counted at step k + 1: the messages of steps 0 .. STEPS - 2 */
        for (k = 0; k + 1 < STEPS; ++k) {
            bool overtaken = false;
            if (due[j][k] < 0) {
                ++lost;
                continue;
            }
            ++received;
            ck_assert(due[j][k] - k <= LAG_MAX);
            for (s2 = k + 1; s2 < STEPS && s2 <= k + LAG_MAX; ++s2) {
                /* a newer one due first or with it, by the last step computed */
                overtaken = overtaken || (due[j][s2] >= 0 && due[j][s2] <= due[j][k] &&
                                          due[j][s2] <= STEPS - 1);
            }
            reordered += overtaken;
        }
        ck_assert_int_eq(tel.link_received[j], received);
        ck_assert_int_eq(tel.link_lost[j], lost);
        ck_assert_int_eq(tel.link_late[j], 0); /* lag <= 7 <= max_neighbour_age = 20 */
        ck_assert_int_eq(tel.link_reordered[j], reordered);
        ck_assert(reordered > 10 && lost > 20); /* the case is exercised */
    }
    ck_assert_int_eq(tel.link_received[2], 0); /* not a configured slot */
}
END_TEST

START_TEST(a_restarted_node_ignores_what_came_before)
{
    static fc_node n;
    fcswarm_neighbour_t out, a;
    fcswarm_telemetry_t tel;
    fcswarm_command_t cmd;
    fcswarm_sensors_t s;
    node_with_neighbours(&n);
    a = nbr_msg(2, 40);
    fc_node_put_neighbour(&n, &a);
    a = nbr_msg(3, 40);
    fc_node_put_neighbour(&n, &a);
    s = sensors_at(50);
    s.p[0] = 123.0f;
    ck_assert_int_eq(fc_node_restart(&n, &s), FC_OK);
    ck_assert_int_eq(n.start_step, 50);
    ck_assert(n.ctl.out.p_est.v[0] == 123.0f); /* initialised from the sensors */
    fc_node_compute(&n, &s, NULL, &out, &tel, &cmd);
    ck_assert_int_eq(tel.step_used, 0);
    a = nbr_msg(2, 45); /* sent before the restart: never used */
    ck_assert_int_eq(fc_node_put_neighbour(&n, &a), 0);
    ck_assert(!fc_node_has_neighbour(&n, 0, 45));
    a = nbr_msg(2, 50);
    fc_node_put_neighbour(&n, &a);
    s = sensors_at(51);
    fc_node_compute(&n, &s, NULL, &out, &tel, &cmd);
    ck_assert_int_eq(tel.step_used, 1);
}
END_TEST

Suite *netmodel_suite(void)
{
    Suite *s = suite_create("netmodel");
    TCase *tc = tcase_create("netmodel");
    tcase_add_test(tc, uniform_is_a_function_of_its_counters);
    tcase_add_test(tc, ideal_network_delivers_everything_at_the_next_step);
    tcase_add_test(tc, independent_losses_have_the_set_rate);
    tcase_add_test(tc, bursts_have_the_set_rate_and_mean_length);
    tcase_add_test(tc, latency_is_delay_plus_jitter_rounded_up_and_reorders);
    tcase_add_test(tc, outages_cut_their_links_for_their_interval);
    tcase_add_test(tc, crashed_uavs_neither_send_nor_hear);
    tcase_add_test(tc, model_travels_in_the_config_message);
    tcase_add_test(tc, node_uses_what_the_model_delivered_by_each_step);
    tcase_add_test(tc, a_restarted_node_ignores_what_came_before);
    tcase_add_test(tc, per_link_counters_match_the_models_decisions);
    suite_add_tcase(s, tc);
    return s;
}
