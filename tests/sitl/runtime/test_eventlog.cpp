// EventLogWriter (sitl/common/run_io.hpp): the bytes LCM's own writer would produce,
// across chunk boundaries and the writer thread, readable by LCM's reader; write errors
// reach the caller.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <lcm/eventlog.h>

#include "run_io.hpp"
#include "runtime_test.h"
#include "runtime_util.hpp"

namespace {

struct Event {
    std::string channel;
    std::vector<std::uint8_t> data;
    std::int64_t timestamp;
};

// A deterministic mix: empty payloads, small ones, and one larger than the writer's
// chunk, on channels of different lengths, with negative and large timestamps.
std::vector<Event> events()
{
    std::vector<Event> ev;
    std::uint64_t x = 0x9E3779B97F4A7C15ull;
    auto next = [&x] {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        return x;
    };
    for (int i = 0; i < 6000; ++i) {
        Event e;
        e.channel = "FCS_CH_" + std::to_string(next() % 1000);
        std::size_t n = static_cast<std::size_t>(next() % 700);
        if (i == 17) n = 0;
        if (i == 2500) n = (std::size_t{3} << 20) + 5;  // > the 1 MiB chunk
        e.data.resize(n);
        for (auto& b : e.data) b = static_cast<std::uint8_t>(next());
        e.timestamp = i == 3 ? -1 : static_cast<std::int64_t>(next() >> 1);
        ev.push_back(std::move(e));
    }
    return ev;
}

std::vector<char> slurp(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

START_TEST(eventlog_writer_matches_lcm_eventlog_byte_for_byte)
{
    const std::string dir = rt::temp_dir();
    const std::vector<Event> ev = events();
    {
        fcswarm::EventLogWriter w(dir + "/ours.lcmlog");
        for (const Event& e : ev) w.write(e.channel.c_str(), e.data, e.timestamp);
        w.close();
    }
    lcm_eventlog_t* ref = lcm_eventlog_create((dir + "/lcm.lcmlog").c_str(), "w");
    ck_assert_ptr_nonnull(ref);
    std::int64_t num = 0;
    for (const Event& e : ev) {
        lcm_eventlog_event_t le{};
        le.eventnum = num++;
        le.timestamp = e.timestamp;
        le.channellen = static_cast<std::int32_t>(e.channel.size());
        le.datalen = static_cast<std::int32_t>(e.data.size());
        le.channel = const_cast<char*>(e.channel.c_str());
        le.data = const_cast<std::uint8_t*>(e.data.data());
        ck_assert_int_eq(lcm_eventlog_write_event(ref, &le), 0);
    }
    lcm_eventlog_destroy(ref);
    const std::vector<char> a = slurp(dir + "/ours.lcmlog"), b = slurp(dir + "/lcm.lcmlog");
    ck_assert_uint_gt(b.size(), std::size_t{4} << 20);
    ck_assert_uint_eq(a.size(), b.size());
    ck_assert_msg(a == b, "the logs differ");

    // and LCM's reader gives every event back, in order
    lcm_eventlog_t* rd = lcm_eventlog_create((dir + "/ours.lcmlog").c_str(), "r");
    ck_assert_ptr_nonnull(rd);
    std::size_t i = 0;
    while (lcm_eventlog_event_t* le = lcm_eventlog_read_next_event(rd)) {
        ck_assert_uint_lt(i, ev.size());
        ck_assert_int_eq(le->eventnum, static_cast<std::int64_t>(i));
        ck_assert_int_eq(le->timestamp, ev[i].timestamp);
        ck_assert_str_eq(le->channel, ev[i].channel.c_str());
        ck_assert_int_eq(le->datalen, static_cast<std::int32_t>(ev[i].data.size()));
        lcm_eventlog_free_event(le);
        ++i;
    }
    lcm_eventlog_destroy(rd);
    ck_assert_uint_eq(i, ev.size());
}
END_TEST

START_TEST(eventlog_writer_reports_a_failed_write)
{
    // /dev/full accepts the open and fails every write: the writer thread's failure must
    // reach the caller, at a later write or at close, never pass silently.
    bool threw = false;
    try {
        fcswarm::EventLogWriter w("/dev/full");
        const std::vector<std::uint8_t> data(4096, 0xab);
        for (int i = 0; i < 2000; ++i) w.write("FCS_X", data, i);
        w.close();
    } catch (const std::runtime_error& e) {
        threw = std::string(e.what()).find("/dev/full") != std::string::npos;
    }
    ck_assert_msg(threw, "no error naming /dev/full");
}
END_TEST

Suite* eventlog_suite(void)
{
    Suite* s = suite_create("eventlog");
    TCase* tc = tcase_create("writer");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, eventlog_writer_matches_lcm_eventlog_byte_for_byte);
    tcase_add_test(tc, eventlog_writer_reports_a_failed_write);
    suite_add_tcase(s, tc);
    return s;
}
