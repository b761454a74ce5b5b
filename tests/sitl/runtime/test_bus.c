/* fc_bus: per-class URLs derived from the base URL. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "runtime_test.h"

#include "fc_bus.h"

static fc_bus parse_ok(const char *url)
{
    fc_bus b;
    char err[256] = "";
    ck_assert_msg(fc_bus_parse(url, &b, err, sizeof err) == 0, "%s: %s", url, err);
    return b;
}

START_TEST(urls_of_the_three_classes)
{
    fc_bus b = parse_ok("udpm://239.255.76.67:7667?ttl=0");
    char url[256], err[256];
    ck_assert_str_eq(b.addr, "239.255.76.67");
    ck_assert_int_eq(b.port, 7667);
    ck_assert_str_eq(b.options, "?ttl=0&recv_buf_size=4194304"); /* added when not given */
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_CONTROL, 0, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_INBOUND, 3, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.255.76.67:7670?ttl=0&recv_buf_size=4194304");
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_NEIGHBOUR, 5, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.255.76.67:8184?ttl=0&recv_buf_size=4194304");
    b = parse_ok("udpm://239.1.2.3:20000?recv_buf_size=1000000");
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_INBOUND, 511, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.1.2.3:20511?recv_buf_size=1000000"); /* kept as given */
    b = parse_ok("udpm://239.1.2.3:20000");
    ck_assert_str_eq(b.options, "?recv_buf_size=4194304");
    b = parse_ok("udpm://239.1.2.3:20000?");
    ck_assert_str_eq(b.options, "?recv_buf_size=4194304");
    /* the comparison layout: everything on the base URL */
    b.single = true;
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_NEIGHBOUR, 5, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.1.2.3:20000?recv_buf_size=4194304");
}
END_TEST

START_TEST(every_group_of_a_run_is_distinct_and_distinct_runs_do_not_meet)
{
    /* two runs whose bases are FC_BUS_SPAN apart, every id: all ports pairwise distinct */
    static char seen[65536];
    const char *bases[] = {"udpm://239.255.76.67:30000?ttl=0", "udpm://239.255.76.67:31024?ttl=0",
                           "udpm://239.255.76.68:32048?ttl=0"};
    size_t r;
    int id, count = 0;
    memset(seen, 0, sizeof seen);
    for (r = 0; r < sizeof bases / sizeof bases[0]; ++r) {
        fc_bus b = parse_ok(bases[r]);
        int port = fc_bus_port(&b, FC_BUS_CONTROL, 0);
        ck_assert(!seen[port]);
        seen[port] = 1;
        ++count;
        for (id = 1; id <= FC_BUS_MAX_ID; ++id) {
            int in = fc_bus_port(&b, FC_BUS_INBOUND, id), out = fc_bus_port(&b, FC_BUS_NEIGHBOUR, id);
            ck_assert_msg(in > 0 && !seen[in], "run %u inbound %d: port %d taken", (unsigned)r, id, in);
            seen[in] = 1;
            ck_assert_msg(out > 0 && !seen[out], "run %u neighbour %d: port %d taken", (unsigned)r, id, out);
            seen[out] = 1;
            count += 2;
        }
    }
    ck_assert_int_eq(count, 3 * (1 + 2 * FC_BUS_MAX_ID));
    {
        fc_bus a = parse_ok(bases[0]), b = parse_ok(bases[1]), c = parse_ok("udpm://239.9.9.9:30001");
        ck_assert(!fc_bus_overlap(&a, &b));
        /* another address on an overlapping port range still meets (Linux delivers by port) */
        ck_assert(fc_bus_overlap(&a, &c));
    }
}
END_TEST

START_TEST(ids_outside_the_layout_are_refused)
{
    fc_bus b = parse_ok("udpm://239.255.76.67:7667");
    char url[256], err[256];
    ck_assert_int_eq(fc_bus_port(&b, FC_BUS_INBOUND, 0), -1);
    ck_assert_int_eq(fc_bus_port(&b, FC_BUS_NEIGHBOUR, FC_BUS_MAX_ID + 1), -1);
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_INBOUND, 512, url, sizeof url, err, sizeof err), -1);
    ck_assert_msg(strstr(err, "512") != NULL && strstr(err, "511") != NULL, "%s", err);
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_INBOUND, 3, url, 10, err, sizeof err), -1); /* too small */
}
END_TEST

START_TEST(parse_errors_are_reported)
{
    static const struct {
        const char *url, *expect;
    } bad[] = {
        {"udp://239.255.76.67:7667", "expected udpm://"},
        {"udpm://239.255.76.67", "no port"},
        {"udpm://239.255.76:7667", "not a dotted-quad"},
        {"udpm://239.255.76.300:7667", "not a dotted-quad"},
        {"udpm://localhost:7667", "not a dotted-quad"},
        {"udpm://192.168.1.1:7667", "not a multicast group"},
        {"udpm://239.255.76.67:", "port is not a number"},
        {"udpm://239.255.76.67:76x7", "unexpected 'x7'"},
        {"udpm://239.255.76.67:0", "out of range"},
        {"udpm://239.255.76.67:65000", "out of range"},
        {"memq://", "expected udpm://"},
    };
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        fc_bus b;
        char err[256] = "";
        ck_assert_msg(fc_bus_parse(bad[i].url, &b, err, sizeof err) == -1, "%s accepted", bad[i].url);
        ck_assert_msg(strstr(err, bad[i].expect) != NULL, "%s: '%s' lacks '%s'", bad[i].url, err, bad[i].expect);
        ck_assert_msg(strstr(err, bad[i].url) != NULL, "%s: the message does not name the URL", bad[i].url);
    }
    ck_assert_int_eq(fc_bus_parse(NULL, NULL, NULL, 0), -1);
}
END_TEST

START_TEST(channel_names)
{
    char ch[64];
    fc_bus_channel(ch, sizeof ch, FC_CH_SENSORS, 3);
    ck_assert_str_eq(ch, "FCS_SENSORS_3");
    fc_bus_channel(ch, sizeof ch, FC_CH_NBR, 12);
    ck_assert_str_eq(ch, "FCS_NBR_12");
}
END_TEST

Suite *bus_suite(void)
{
    Suite *s = suite_create("bus");
    TCase *tc = tcase_create("urls");
    tcase_add_test(tc, urls_of_the_three_classes);
    tcase_add_test(tc, every_group_of_a_run_is_distinct_and_distinct_runs_do_not_meet);
    tcase_add_test(tc, ids_outside_the_layout_are_refused);
    tcase_add_test(tc, parse_errors_are_reported);
    tcase_add_test(tc, channel_names);
    suite_add_tcase(s, tc);
    return s;
}
