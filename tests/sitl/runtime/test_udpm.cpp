// fc_udpm: LCM's udpm datagrams received on the caller's thread. Framing of every kind
// of datagram LCM's own receiver drops, and a real group: what lcm_publish sends arrives
// at the subscribed handlers, every payload byte for byte and in order, in bursts larger
// than one recvmmsg batch; other channels are not handed over.
#include <cstring>
#include <unistd.h>
#include <string>
#include <vector>

#include <lcm/lcm.h>

#include "fc_bus.h"
#include "fc_udpm.h"
#include "runtime_test.h"
#include "runtime_util.hpp"

namespace {

std::vector<unsigned char> datagram(std::uint32_t magic, const std::string& channel, const std::string& payload)
{
    std::vector<unsigned char> d = {static_cast<unsigned char>(magic >> 24), static_cast<unsigned char>(magic >> 16),
                                    static_cast<unsigned char>(magic >> 8), static_cast<unsigned char>(magic),
                                    0, 0, 0, 7};
    d.insert(d.end(), channel.begin(), channel.end());
    d.push_back(0);
    d.insert(d.end(), payload.begin(), payload.end());
    return d;
}

bool frames(const std::vector<unsigned char>& d, std::string* channel = nullptr, std::string* payload = nullptr)
{
    const char* ch = nullptr;
    const unsigned char* p = nullptr;
    std::size_t n = 0;
    if (!fc_udpm_frame(d.data(), d.size(), &ch, &p, &n)) return false;
    if (channel) *channel = ch;
    if (payload) payload->assign(reinterpret_cast<const char*>(p), n);
    return true;
}

struct Got {
    std::vector<std::string> payloads;
    std::vector<std::string> channels;
};

extern "C" void on_message(const lcm_recv_buf_t* rb, const char* channel, void* user)
{
    Got* g = static_cast<Got*>(user);
    g->payloads.emplace_back(static_cast<const char*>(rb->data), rb->data_size);
    g->channels.emplace_back(channel);
}

}  // namespace

START_TEST(framing_takes_lc02_and_drops_what_lcm_drops)
{
    std::string ch, pl;
    ck_assert(frames(datagram(0x4c433032u, "FCS_TEL", std::string("\x01\x00\x02", 3)), &ch, &pl));
    ck_assert_str_eq(ch.c_str(), "FCS_TEL");
    ck_assert_int_eq(static_cast<int>(pl.size()), 3);
    ck_assert(pl[1] == '\0' && pl[2] == '\x02');
    ck_assert(frames(datagram(0x4c433032u, "X", ""), &ch, &pl) && pl.empty());  // an empty payload
    ck_assert(!frames(datagram(0x4c433033u, "FCS_TEL", "abc")));                 // a fragment (LC03)
    ck_assert(!frames(datagram(0x12345678u, "FCS_TEL", "abc")));                 // another protocol
    ck_assert(!frames(datagram(0x4c433032u, "", "abc")));                        // no channel name
    ck_assert(frames(datagram(0x4c433032u, std::string(63, 'c'), "x")));         // LCM's longest name
    ck_assert(!frames(datagram(0x4c433032u, std::string(64, 'c'), "x")));        // one longer
    std::vector<unsigned char> no_nul = datagram(0x4c433032u, "FCS_TEL", "");
    no_nul.pop_back();  // the channel's NUL
    ck_assert(!frames(no_nul));
    const std::vector<unsigned char> full = datagram(0x4c433032u, "A", "");
    for (std::size_t n = 0; n < full.size(); ++n)  // cut before the name's NUL
        ck_assert(!frames(std::vector<unsigned char>(full.begin(), full.begin() + static_cast<long>(n))));
    ck_assert(frames(full));
}
END_TEST

START_TEST(a_burst_published_by_lcm_arrives_in_order_at_its_channel)
{
    fc_bus bus;
    char err[256];
    ck_assert(fc_bus_parse(rt::private_url().c_str(), &bus, err, sizeof err) == 0);
    const int port = fc_bus_port(&bus, FC_BUS_INBOUND, 7);
    char group[16];
    ck_assert(fc_bus_group(&bus, FC_BUS_INBOUND, 7, group, sizeof group) == 0);
    fc_udpm u;
    ck_assert_msg(fc_udpm_open(&u, group, port, fc_bus_recv_buf(&bus), err, sizeof err) == 0, "%s", err);
    // UAV 8's group on the same port, joined too: its datagrams must not reach u
    // (IP_MULTICAST_ALL = 0; with Linux's default u would get them)
    fc_udpm other;
    char group8[16], url8[256];
    ck_assert(fc_bus_group(&bus, FC_BUS_INBOUND, 8, group8, sizeof group8) == 0);
    ck_assert_msg(fc_udpm_open(&other, group8, port, 0, err, sizeof err) == 0, "%s", err);
    ck_assert(fc_bus_url(&bus, FC_BUS_INBOUND, 8, url8, sizeof url8, err, sizeof err) == 0);
    lcm_t* pub8 = lcm_create(url8);
    ck_assert(pub8 != nullptr);
    Got a, b;
    ck_assert(fc_udpm_subscribe(&u, "FCS_A", on_message, &a) == 0);
    ck_assert(fc_udpm_subscribe(&u, "FCS_B", on_message, &b) == 0);
    char url[256];
    ck_assert(fc_bus_url(&bus, FC_BUS_INBOUND, 7, url, sizeof url, err, sizeof err) == 0);
    lcm_t* pub = lcm_create(url);
    ck_assert(pub != nullptr);
    // 3 x FC_UDPM_BATCH + 5 messages: several recvmmsg calls; every third on a channel
    // nobody subscribed; sizes from 0 to 4 kB, each byte a function of (message, position)
    const int count = 3 * FC_UDPM_BATCH + 5;
    std::vector<std::string> sent_a, sent_b;
    for (int m = 0; m < count; ++m) {
        std::string p(static_cast<std::size_t>((m * 97) % 4096), '\0');
        for (std::size_t i = 0; i < p.size(); ++i) p[i] = static_cast<char>((m * 31 + static_cast<int>(i)) & 0xff);
        const char* ch = m % 3 == 2 ? "FCS_OTHER" : (m % 3 == 0 ? "FCS_A" : "FCS_B");
        ck_assert(lcm_publish(pub, ch, p.data(), static_cast<unsigned>(p.size())) == 0);
        ck_assert(lcm_publish(pub8, "FCS_A", "8", 1) == 0);  // UAV 8's, same channel, same port
        if (m % 3 == 0) sent_a.push_back(p);
        if (m % 3 == 1) sent_b.push_back(p);
    }
    static fc_udpm_buffers buffers;
    int taken = 0;
    for (int tries = 0; tries < 200 && taken < count; ++tries) {  // at most 2 s
        const int n = fc_udpm_drain(&u, &buffers);
        ck_assert_int_ge(n, 0);
        taken += n;
        if (taken < count) usleep(10000);
    }
    ck_assert_int_eq(taken, count);
    ck_assert_int_eq(static_cast<int>(u.received), count);
    ck_assert_int_eq(static_cast<int>(u.dropped), 0);
    ck_assert(a.payloads == sent_a);
    ck_assert(b.payloads == sent_b);
    for (const auto& c : a.channels) ck_assert_str_eq(c.c_str(), "FCS_A");
    ck_assert_int_eq(fc_udpm_drain(&u, &buffers), 0);  // nothing left, and no wait for it
    Got none;
    ck_assert(fc_udpm_subscribe(&other, "FCS_A", on_message, &none) == 0);
    ck_assert_int_eq(fc_udpm_drain(&other, &buffers), count);  // UAV 8's group had its own
    for (const auto& p : none.payloads) ck_assert_str_eq(p.c_str(), "8");
    fc_udpm_close(&other);
    lcm_destroy(pub8);
    lcm_destroy(pub);
    fc_udpm_close(&u);
    ck_assert_int_eq(u.fd, -1);
}
END_TEST

START_TEST(open_names_the_group_and_subscribe_has_limits)
{
    fc_udpm u;
    char err[256] = "";
    ck_assert(fc_udpm_open(&u, "not-an-address", 20000, 0, err, sizeof err) == -1);
    ck_assert_msg(std::strstr(err, "group not-an-address:20000") != nullptr, "%s", err);
    ck_assert_int_eq(u.fd, -1);
    fc_udpm s;
    std::memset(&s, 0, sizeof s);
    s.fd = -1;
    for (int i = 0; i < FC_UDPM_MAX_SUBS; ++i) ck_assert(fc_udpm_subscribe(&s, "C", on_message, nullptr) == 0);
    ck_assert(fc_udpm_subscribe(&s, "C", on_message, nullptr) == -1);
    s.n_subs = 0;
    ck_assert(fc_udpm_subscribe(&s, std::string(64, 'c').c_str(), on_message, nullptr) == -1);
    ck_assert_int_eq(fc_udpm_drain(&s, nullptr), 0);  // closed: nothing, no socket call
}
END_TEST

Suite* udpm_suite(void)
{
    Suite* s = suite_create("udpm");
    TCase* tc = tcase_create("receive");
    tcase_set_timeout(tc, 20);
    tcase_add_test(tc, framing_takes_lc02_and_drops_what_lcm_drops);
    tcase_add_test(tc, a_burst_published_by_lcm_arrives_in_order_at_its_channel);
    tcase_add_test(tc, open_names_the_group_and_subscribe_has_limits);
    suite_add_tcase(s, tc);
    return s;
}
