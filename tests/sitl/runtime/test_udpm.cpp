// fc_udpm: LCM's udpm datagrams received on the caller's thread. Framing of every kind
// of datagram LCM's own receiver drops, and a real group: what lcm_publish sends arrives
// at the subscribed handlers, every payload byte for byte and in order, in bursts larger
// than one recvmmsg batch; other channels are not handed over. Sending (fc_udpm_tx): the
// datagrams are byte for byte those lcm_publish (fc_runkey_publish, with the run key)
// sends, sequence numbers included, in the order queued; what does not fit is refused.
#include <cstring>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>
#include <string>
#include <vector>

#include <lcm/lcm.h>

#include "fc_bus.h"
#include "fc_runkey.h"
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

namespace {

// A plain socket on group:port (no LCM, no fc_udpm framing): the raw datagrams.
int raw_listener(const char* group, int port)
{
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    const int one = 1, zero = 0;
    sockaddr_in sa{};
    sa.sin_family = AF_INET;
    sa.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, group, &sa.sin_addr);
    ip_mreq mreq{};
    mreq.imr_multiaddr = sa.sin_addr;
    mreq.imr_interface.s_addr = htonl(INADDR_ANY);
    if (fd < 0 || setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0 ||
        bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0 ||
        setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0 ||
        setsockopt(fd, IPPROTO_IP, IP_MULTICAST_ALL, &zero, sizeof zero) != 0)
        return -1;
    timeval tv{2, 0};  // a datagram that never comes fails the test after 2 s
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    return fd;
}

std::vector<unsigned char> next_datagram(int fd)
{
    std::vector<unsigned char> b(70000);
    const ssize_t n = recv(fd, b.data(), b.size(), 0);
    b.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return b;
}

// What lcm_publish (with the run key: fc_runkey_publish) puts on the wire for each
// (channel, payload), and what fc_udpm_tx sends for the same, from fresh senders.
void same_bytes_as_lcm(const std::vector<std::pair<std::string, std::string>>& msgs)
{
    fc_bus bus;
    char err[256], url[256], group[16];
    ck_assert(fc_bus_parse(rt::private_url().c_str(), &bus, err, sizeof err) == 0);
    ck_assert(fc_bus_url(&bus, FC_BUS_INBOUND, 3, url, sizeof url, err, sizeof err) == 0);
    ck_assert(fc_bus_group(&bus, FC_BUS_INBOUND, 3, group, sizeof group) == 0);
    const int port = fc_bus_port(&bus, FC_BUS_INBOUND, 3);
    const int fd = raw_listener(group, port);
    ck_assert_int_ge(fd, 0);
    lcm_t* lcm = lcm_create(url);
    ck_assert(lcm != nullptr);
    for (const auto& m : msgs) ck_assert(fc_runkey_publish(lcm, m.first.c_str(), m.second.data(), m.second.size()) == 0);
    std::vector<std::vector<unsigned char>> by_lcm;
    for (std::size_t i = 0; i < msgs.size(); ++i) by_lcm.push_back(next_datagram(fd));
    lcm_destroy(lcm);
    static fc_udpm_tx tx;
    fc_udpm_dest to;
    ck_assert_msg(fc_udpm_tx_open(&tx, fc_udpm_ttl(bus.options), err, sizeof err) == 0, "%s", err);
    ck_assert(fc_udpm_dest_of(&to, &bus, FC_BUS_INBOUND, 3) == 0);
    for (const auto& m : msgs) ck_assert(fc_udpm_tx_queue(&tx, &to, m.first.c_str(), m.second.data(), m.second.size()) == 0);
    ck_assert_int_eq(tx.n, static_cast<int>(msgs.size()));
    ck_assert_int_eq(fc_udpm_tx_flush(&tx), 0);
    ck_assert_int_eq(tx.n, 0);
    ck_assert_int_eq(static_cast<int>(tx.sent), static_cast<int>(msgs.size()));
    for (std::size_t i = 0; i < msgs.size(); ++i) {
        const std::vector<unsigned char> mine = next_datagram(fd);
        ck_assert_int_gt(static_cast<int>(mine.size()), 8);
        ck_assert_msg(mine == by_lcm[i], "datagram %d (%s): %d bytes, LCM's %d", static_cast<int>(i),
                      msgs[i].first.c_str(), static_cast<int>(mine.size()), static_cast<int>(by_lcm[i].size()));
    }
    fc_udpm_tx_close(&tx);
    close(fd);
}

}  // namespace

START_TEST(tx_sends_what_lcm_publish_sends)
{
    // "FCS_SENSORS_3", its NUL, the payload and its trailer: 1400 bytes, the most the queue takes
    const std::string big(static_cast<std::size_t>(fc_udpm_tx_room("FCS_SENSORS_3")), '\x5a');
    const std::vector<std::pair<std::string, std::string>> msgs = {
        {"FCS_SENSORS_3", std::string("\x00\x01\x02\xff", 4)},
        {"FCS_NBR_3", "neighbour: no run-key trailer"},
        {"FCS_SENSORS_3", ""},
        {"FCS_SENSORS_3", big},
    };
    fc_runkey_set(nullptr);
    same_bytes_as_lcm(msgs);  // no run key: the payloads as they are
    std::uint8_t key[FC_RUNKEY_BYTES];
    for (int i = 0; i < FC_RUNKEY_BYTES; ++i) key[i] = static_cast<std::uint8_t>(7 * i + 1);
    fc_runkey_set(key);
    same_bytes_as_lcm(msgs);  // with it: the trailer on every channel but FCS_NBR_*
    fc_runkey_set(nullptr);
}
END_TEST

START_TEST(tx_refuses_what_is_no_short_datagram_and_keeps_order_past_one_batch)
{
    static fc_udpm_tx tx;
    fc_udpm_dest to;
    char err[256];
    fc_runkey_set(nullptr);
    ck_assert_msg(fc_udpm_tx_open(&tx, 0, err, sizeof err) == 0, "%s", err);
    ck_assert(fc_udpm_dest_init(&to, "239.255.1.2", 0) == -1);  // no port
    ck_assert(fc_udpm_dest_init(&to, "not-an-address", 7000) == -1);
    fc_bus bus;
    ck_assert(fc_bus_parse(rt::private_url().c_str(), &bus, err, sizeof err) == 0);
    ck_assert(fc_udpm_dest_of(&to, &bus, FC_BUS_INBOUND, 0) == -1);  // id 0 has no group
    ck_assert(fc_udpm_dest_of(&to, &bus, FC_BUS_INBOUND, 5) == 0);
    const std::string fits(static_cast<std::size_t>(fc_udpm_tx_room("C")), 'x');
    ck_assert(fc_udpm_tx_queue(&tx, &to, "C", fits.data(), fits.size()) == 0);
    ck_assert(fc_udpm_tx_queue(&tx, &to, "C", (fits + "x").data(), fits.size() + 1) == -1);  // one byte more
    ck_assert(fc_udpm_tx_queue(&tx, &to, "", "x", 1) == -1);                               // no channel name
    ck_assert(fc_udpm_tx_queue(&tx, &to, std::string(64, 'c').c_str(), "x", 1) == -1);      // LCM's limit is 63
    ck_assert_int_eq(fc_udpm_tx_commit(&tx, -1), -1);  // an encoder that found no room
    ck_assert_int_eq(tx.n, 1);
    ck_assert_int_eq(static_cast<int>(to.seqno), 1);   // refusals take no sequence number
    ck_assert_int_eq(fc_udpm_tx_flush(&tx), 0);
    // 2 x FC_UDPM_TX_MAX + 3: the queue is sent when full, every datagram in order
    char group[16];
    ck_assert(fc_bus_group(&bus, FC_BUS_INBOUND, 5, group, sizeof group) == 0);
    const int fd = raw_listener(group, fc_bus_port(&bus, FC_BUS_INBOUND, 5));
    ck_assert_int_ge(fd, 0);
    const int count = 2 * FC_UDPM_TX_MAX + 3;
    for (int m = 0; m < count; ++m) {
        const std::string p = std::to_string(m);
        ck_assert(fc_udpm_tx_queue(&tx, &to, "FCS_X", p.data(), p.size()) == 0);
    }
    ck_assert_int_eq(fc_udpm_tx_flush(&tx), 0);
    for (int m = 0; m < count; ++m) {
        std::string ch, pl;
        ck_assert(frames(next_datagram(fd), &ch, &pl));
        ck_assert_str_eq(ch.c_str(), "FCS_X");
        ck_assert_str_eq(pl.c_str(), std::to_string(m).c_str());
    }
    close(fd);
    fc_udpm_tx_close(&tx);
    ck_assert_int_eq(tx.fd, -1);
    ck_assert(fc_udpm_tx_queue(&tx, &to, "C", "x", 1) == -1);  // closed
    ck_assert_int_eq(fc_udpm_ttl("?ttl=1&recv_buf_size=4194304"), 1);
    ck_assert_int_eq(fc_udpm_ttl("?recv_buf_size=4194304&ttl=0"), 0);
    ck_assert_int_eq(fc_udpm_ttl("?recv_buf_size=4194304"), 0);  // LCM's default
    ck_assert_int_eq(fc_udpm_ttl("?xttl=5"), 0);                 // not the ttl key
    ck_assert_int_eq(fc_udpm_ttl("?ttl=999"), 255);
}
END_TEST

START_TEST(one_socket_takes_the_groups_it_joined_and_no_other)
{
    // a node's one socket for its neighbours' groups: UAVs 4 and 6 joined, 5 not
    fc_bus bus;
    char err[256], g[3][16];
    ck_assert(fc_bus_parse(rt::private_url().c_str(), &bus, err, sizeof err) == 0);
    const int port = fc_bus_port(&bus, FC_BUS_NEIGHBOUR, 4);
    for (int i = 0; i < 3; ++i) ck_assert(fc_bus_group(&bus, FC_BUS_NEIGHBOUR, 4 + i, g[i], sizeof g[i]) == 0);
    fc_udpm u;
    ck_assert_msg(fc_udpm_open(&u, nullptr, port, 0, err, sizeof err) == 0, "%s", err);
    ck_assert_msg(fc_udpm_join(&u, g[0], err, sizeof err) == 0, "%s", err);
    ck_assert_msg(fc_udpm_join(&u, g[2], err, sizeof err) == 0, "%s", err);
    ck_assert(fc_udpm_join(&u, "not-an-address", err, sizeof err) == -1);
    Got got;
    ck_assert(fc_udpm_subscribe(&u, "FCS_NBR", on_message, &got) == 0);
    static fc_udpm_tx tx;
    fc_udpm_dest to[3];
    ck_assert_msg(fc_udpm_tx_open(&tx, 0, err, sizeof err) == 0, "%s", err);
    for (int i = 0; i < 3; ++i) {
        ck_assert(fc_udpm_dest_of(&to[i], &bus, FC_BUS_NEIGHBOUR, 4 + i) == 0);
        const std::string p = std::to_string(4 + i);
        ck_assert(fc_udpm_tx_queue(&tx, &to[i], "FCS_NBR", p.data(), p.size()) == 0);
    }
    ck_assert_int_eq(fc_udpm_tx_flush(&tx), 0);
    static fc_udpm_buffers buffers;
    for (int tries = 0; tries < 200 && got.payloads.size() < 2; ++tries) {  // at most 2 s
        ck_assert_int_ge(fc_udpm_drain(&u, &buffers), 0);
        if (got.payloads.size() < 2) usleep(10000);
    }
    usleep(20000);  // UAV 5's, had it been delivered, is in by now
    ck_assert_int_ge(fc_udpm_drain(&u, &buffers), 0);
    ck_assert(got.payloads == (std::vector<std::string>{"4", "6"}));
    fc_udpm_tx_close(&tx);
    fc_udpm_close(&u);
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
    tcase_add_test(tc, tx_sends_what_lcm_publish_sends);
    tcase_add_test(tc, one_socket_takes_the_groups_it_joined_and_no_other);
    tcase_add_test(tc, tx_refuses_what_is_no_short_datagram_and_keeps_order_past_one_batch);
    suite_add_tcase(s, tc);
    return s;
}
