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
    ck_assert_int_eq(fc_bus_recv_buf(&b), 4194304);
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_CONTROL, 0, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304");
    /* the class is the port, the UAV the group address */
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_INBOUND, 3, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.255.0.3:7668?ttl=0&recv_buf_size=4194304");
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_NEIGHBOUR, 5, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.255.0.5:7669?ttl=0&recv_buf_size=4194304");
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_NEIGHBOUR, 1000, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.255.3.232:7669?ttl=0&recv_buf_size=4194304");
    b = parse_ok("udpm://239.1.2.3:20000?recv_buf_size=1000000");
    ck_assert_int_eq(fc_bus_recv_buf(&b), 1000000);
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_INBOUND, FC_BUS_MAX_ID, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.1.255.255:20001?recv_buf_size=1000000"); /* kept as given */
    b = parse_ok("udpm://239.1.2.3:20000");
    ck_assert_str_eq(b.options, "?recv_buf_size=4194304");
    b = parse_ok("udpm://239.1.2.3:20000?");
    ck_assert_str_eq(b.options, "?recv_buf_size=4194304");
    b = parse_ok("udpm://239.1.2.3:20000?recv_buf_size=12x");
    ck_assert_int_eq(fc_bus_recv_buf(&b), 0); /* not a number: the kernel's default */
    b = parse_ok("udpm://239.1.2.3:20000?recv_buf_size=99999999999&ttl=0");
    ck_assert_int_eq(fc_bus_recv_buf(&b), 0); /* beyond an int */
    /* the comparison layout: everything on the base URL */
    b = parse_ok("udpm://239.1.2.3:20000");
    b.single = true;
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_NEIGHBOUR, 5, url, sizeof url, err, sizeof err), 0);
    ck_assert_str_eq(url, "udpm://239.1.2.3:20000?recv_buf_size=4194304");
}
END_TEST

/* The (group, port) of a class and id; 0 if the group is not a dotted quad. */
static int group_port(const fc_bus *b, fc_bus_class cls, int id, int o[4], int *port)
{
    char g[16];
    *port = fc_bus_port(b, cls, id);
    return fc_bus_group(b, cls, id, g, sizeof g) == 0 && sscanf(g, "%d.%d.%d.%d", &o[0], &o[1], &o[2], &o[3]) == 4;
}

START_TEST(every_group_of_a_run_is_distinct_and_distinct_runs_do_not_meet)
{
    /* three runs whose bases are FC_BUS_SPAN apart (one on another address), every id of
     * the firmware's range: each (group, port) belongs to one class and one id of one run */
    const char *bases[] = {"udpm://239.255.76.67:30000?ttl=0", "udpm://239.255.76.67:30003?ttl=0",
                           "udpm://239.7.76.68:30006?ttl=0"};
    static unsigned char seen_port[65536];
    size_t r;
    int id;
    memset(seen_port, 0, sizeof seen_port);
    ck_assert_int_eq(FC_BUS_MAX_ID, 65535);
    for (r = 0; r < sizeof bases / sizeof bases[0]; ++r) {
        fc_bus b = parse_ok(bases[r]);
        int o[4], port, c, bad = 0, first_bad = 0;
        ck_assert(group_port(&b, FC_BUS_CONTROL, 0, o, &port));
        ck_assert(o[0] == 239 && port == b.port);
        for (c = 0; c < FC_BUS_SPAN; ++c) { /* the runs' port ranges are disjoint */
            ck_assert_msg(!seen_port[b.port + c], "run %u: port %d of another run", (unsigned)r, b.port + c);
            seen_port[b.port + c] = 1;
        }
        for (id = 1; id <= FC_BUS_MAX_ID; ++id) { /* counted, then asserted once (speed) */
            int oi[4], on[4], pi, pn;
            /* one group per id (the id is its address's low 16 bits), the class apart by port */
            const int ok = group_port(&b, FC_BUS_INBOUND, id, oi, &pi) &&
                           group_port(&b, FC_BUS_NEIGHBOUR, id, on, &pn) && oi[0] == o[0] && oi[1] == o[1] &&
                           oi[2] * 256 + oi[3] == id && memcmp(oi, on, sizeof oi) == 0 &&
                           pi == b.port + FC_BUS_INBOUND_PORT && pn == b.port + FC_BUS_NEIGHBOUR_PORT &&
                           pi != pn && pi != b.port && pn != b.port && pn < b.port + FC_BUS_SPAN;
            if (!ok && bad++ == 0) {
                first_bad = id;
            }
        }
        ck_assert_msg(bad == 0, "run %u: %d ids with a wrong group, the first %d", (unsigned)r, bad, first_bad);
    }
    {
        fc_bus a = parse_ok(bases[0]), b = parse_ok(bases[1]), c = parse_ok("udpm://239.9.9.9:30001");
        ck_assert(!fc_bus_overlap(&a, &b));
        /* another address on an overlapping port range still meets (its control group is
         * joined by processes with LCM's receiver, which takes every group on the port) */
        ck_assert(fc_bus_overlap(&a, &c));
    }
}
END_TEST

START_TEST(ids_outside_the_layout_are_refused)
{
    fc_bus b = parse_ok("udpm://239.255.76.67:7667");
    char url[256], err[256], g[16];
    ck_assert_int_eq(fc_bus_port(&b, FC_BUS_INBOUND, 0), -1);
    ck_assert_int_eq(fc_bus_port(&b, FC_BUS_NEIGHBOUR, FC_BUS_MAX_ID + 1), -1);
    ck_assert_int_eq(fc_bus_group(&b, FC_BUS_NEIGHBOUR, FC_BUS_MAX_ID + 1, g, sizeof g), -1);
    ck_assert_str_eq(g, "");
    ck_assert_int_eq(fc_bus_url(&b, FC_BUS_INBOUND, 65536, url, sizeof url, err, sizeof err), -1);
    ck_assert_msg(strstr(err, "65536") != NULL && strstr(err, "65535") != NULL, "%s", err);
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
        {"udpm://224.0.1.2:7667", "224.0.0.0/24 is link-local"},
        {"udpm://192.168.1.1:7667", "not a multicast group"},
        {"udpm://239.255.76.67:", "port is not a number"},
        {"udpm://239.255.76.67:76x7", "unexpected 'x7'"},
        {"udpm://239.255.76.67:0", "out of range"},
        {"udpm://239.255.76.67:65534", "out of range"},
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
