// The log authentication chain of EventLogWriter (sitl/common/run_io.hpp LogChain,
// lcmtypes/log_tag_t.lcm): the writer thread and the caller's thread write the same bytes;
// the records are those of an unauthenticated log with the tag records in between (the
// event numbers aside); every tag is the chain recomputed here from the file's bytes
// (tests/tools/test_logauth.py checks it against Python's hashlib.blake2s); the eight
// leaves (LogLanes) are the same vectorised and portable, and equal a reference built
// here from the parameter block and the firmware's fc_blake2s.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "fc_blake2s.h"
#include "log_lanes.hpp"
#include "run_io.hpp"
#include "runtime_test.h"
#include "runtime_util.hpp"

namespace {

const std::string kToml = "[run]\nduration_s = 1.0\n# a scenario text\n";

std::vector<std::uint8_t> master()
{
    std::vector<std::uint8_t> m(32);
    for (std::size_t i = 0; i < m.size(); ++i) m[i] = static_cast<std::uint8_t>(0x40 + 3 * i);
    return m;
}

// 400 "steps" of 1 .. 30 records of 0 .. 9000 bytes (in some steps up to 200 kB; the
// log spans several of the writer's 1 MiB chunks),
// a tag after each step but the last (close() writes the final one).
void write_log(const std::string& path, bool threaded, bool authenticated)
{
    fcswarm::EventLogWriter w(path, threaded);
    if (authenticated) w.authenticate(std::make_unique<fcswarm::LogChain>(master().data(), kToml));
    std::mt19937_64 next(20261216u);
    for (int k = 0; k < 400; ++k) {
        const int n = 1 + static_cast<int>(next() % 30);
        for (int r = 0; r < n; ++r) {
            std::vector<std::uint8_t> d(static_cast<std::size_t>(next() % (k % 97 == 5 ? 200000 : 9000)));
            for (auto& b : d) b = static_cast<std::uint8_t>(next());
            w.write(r % 2 ? "FCS_TEL" : "FCS_TRUTH", d, 10000 * k + r);
        }
        if (k < 399) w.tag(k, 10000 * k);
    }
    w.write("FCS_RUN_INFO", std::vector<std::uint8_t>(77, 1), 4000000);
    w.close();
}

std::vector<std::uint8_t> slurp(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::uint64_t be(const std::uint8_t* p, int n)
{
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v = v << 8 | p[i];
    return v;
}

// Leaf j of LogLanes, as log_lanes.hpp defines it: the stripes j, j + 8, ... of msg, hashed
// with BLAKE2s-256 keyed with key whose h starts as IV ^ the parameter block (RFC 7693
// sec 2.5, 2.8: digest 32, key 32, fanout 8, depth 2, leaf length 0, node offset j, node
// depth 0, inner length 32, no salt or personalisation).
std::vector<std::uint8_t> reference_leaves(const std::uint8_t key[32], const std::uint8_t* msg, std::size_t n)
{
    std::vector<std::uint8_t> out(8 * 32);
    for (std::size_t j = 0; j < 8; ++j) {
        std::vector<std::uint8_t> leaf;
        for (std::size_t at = 64 * j; at < n; at += 8 * 64)
            leaf.insert(leaf.end(), msg + at, msg + std::min(n, at + 64));
        std::uint8_t param[32] = {32, 32, 8, 2};
        param[8] = static_cast<std::uint8_t>(j);  // node offset, little-endian
        param[15] = 32;                            // inner length
        fc_blake2s_state st;
        fc_blake2s_init(&st, 32, key, 32);
        for (int w = 0; w < 8; ++w) {
            const std::uint8_t* q = param + 4 * w;
            st.h[w] = fc_blake2s_iv[w] ^ (std::uint32_t{q[0]} | std::uint32_t{q[1]} << 8 | std::uint32_t{q[2]} << 16 |
                                          std::uint32_t{q[3]} << 24);
        }
        fc_blake2s_update(&st, leaf.data(), leaf.size());
        fc_blake2s_final(&st, out.data() + 32 * j);
    }
    return out;
}

}  // namespace

START_TEST(the_leaves_are_the_same_vectorised_portable_and_from_the_reference)
{
    using fcswarm::LogLanes;
    std::uint8_t key[32];
    for (int i = 0; i < 32; ++i) key[i] = static_cast<std::uint8_t>(7 * i + 1);
    LogLanes best(key), avx2(key, LogLanes::Impl::avx2), slow(key, LogLanes::Impl::portable);
    ck_assert_str_eq(slow.variant(), "portable");
    if (!best.vectorised())
        std::fprintf(stderr, "logchain: this CPU has no AVX2: only the portable leaves are checked\n");
    else if (std::strcmp(best.variant(), "avx2") == 0)
        std::fprintf(stderr, "logchain: this CPU has no AVX-512VL: that variant is not checked\n");
    LogLanes* const all[] = {&best, &avx2, &slow};
    std::mt19937_64 next(7693u);
    // lengths around the stripe and superblock sizes, then random ones up to 70 kB; each
    // message fed in random cuts (1 byte .. 5 superblocks; one piece for the portable
    // leaves), several messages per object
    std::vector<std::size_t> lengths = {0, 1, 63, 64, 65, 511, 512, 513, 1023, 1024, 1025, 1536, 4096};
    for (int i = 0; i < 60; ++i) lengths.push_back(static_cast<std::size_t>(next() % 70000));
    for (std::size_t n : lengths) {
        std::vector<std::uint8_t> msg(n);
        for (auto& b : msg) b = static_cast<std::uint8_t>(next());
        const std::vector<std::uint8_t> ref = reference_leaves(key, msg.data(), n);
        for (LogLanes* l : all) {
            if (l == &slow) {
                l->absorb(msg.data(), n);
            } else {
                for (std::size_t at = 0; at < n;) {
                    const std::size_t k = std::min(n - at, 1 + static_cast<std::size_t>(next() % 2600));
                    l->absorb(msg.data() + at, k);
                    at += k;
                }
            }
            std::uint8_t d[LogLanes::kDigestBytes];
            l->finish(d);
            ck_assert_msg(std::memcmp(d, ref.data(), sizeof d) == 0, "%s leaves of %zu bytes differ from the reference",
                          l->variant(), n);
        }
    }
}
END_TEST

START_TEST(the_chain_is_the_same_from_either_thread_and_recomputes)
{
    const std::string dir = rt::temp_dir();
    write_log(dir + "/t.lcmlog", true, true);
    write_log(dir + "/s.lcmlog", false, true);
    write_log(dir + "/plain.lcmlog", true, false);
    const std::vector<std::uint8_t> t = slurp(dir + "/t.lcmlog"), s = slurp(dir + "/s.lcmlog"),
                                    plain = slurp(dir + "/plain.lcmlog");
    ck_assert_uint_gt(t.size(), std::size_t{4} << 20);
    ck_assert_msg(t == s, "threaded and sync authenticated logs differ");

    // the log key, as PROTOCOL.md defines it
    std::uint8_t in[14 + 32], key[32];
    std::memcpy(in, "fcswarm log v2", 14);
    fc_blake2s_hash(in + 14, 32, nullptr, 0, reinterpret_cast<const std::uint8_t*>(kToml.data()), kToml.size());
    fc_blake2s_hash(key, 32, master().data(), 32, in, sizeof in);

    std::uint8_t prev[16] = {0};
    std::size_t at = 0, start = 0, tags = 0, events = 0;
    std::vector<std::uint8_t> stripped;  // the records but the tags, numbered again
    std::int64_t num = 0;
    while (at < t.size()) {
        ck_assert_uint_eq(be(&t[at], 4), 0xEDA1DA01u);
        ck_assert_uint_eq(be(&t[at + 4], 8), events);
        const std::size_t cl = be(&t[at + 20], 4), dl = be(&t[at + 24], 4);
        const std::string ch(reinterpret_cast<const char*>(&t[at + 28]), cl);
        const std::size_t data = at + 28 + cl, end = data + dl;
        if (ch == fcswarm::kChLogTag) {
            ck_assert_uint_eq(dl, 48);
            const std::size_t field = end - 16;
            std::vector<std::uint8_t> covered(prev, prev + 16);
            const std::vector<std::uint8_t> leaves = reference_leaves(key, t.data() + start, field - start);
            covered.insert(covered.end(), leaves.begin(), leaves.end());
            std::uint8_t c[16];
            fc_blake2s_hash(c, 16, key, 32, covered.data(), covered.size());
            ck_assert_msg(std::memcmp(c, &t[field], 16) == 0, "tag record %zu does not verify", tags);
            ck_assert_uint_eq(be(&t[data + 8], 8), tags);                      // seq
            ck_assert_uint_eq(be(&t[data + 24], 8), field - start);            // bytes
            const std::int32_t step = static_cast<std::int32_t>(be(&t[data + 16], 4));
            ck_assert_int_eq(step, tags < 399 ? static_cast<std::int32_t>(tags) : -1);
            std::memcpy(prev, c, 16);
            start = end;
            ++tags;
        } else {
            std::vector<std::uint8_t> ev(t.begin() + static_cast<long>(at), t.begin() + static_cast<long>(end));
            for (int i = 0; i < 8; ++i) ev[4 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(num >> (56 - 8 * i));
            ++num;
            stripped.insert(stripped.end(), ev.begin(), ev.end());
        }
        at = end;
        ++events;
    }
    ck_assert_uint_eq(at, t.size());
    ck_assert_uint_eq(start, t.size());  // ends with a tag record
    ck_assert_uint_eq(tags, 400);        // 399 tag() calls and close()'s
    ck_assert_msg(stripped == plain, "the records differ from an unauthenticated log's");
    // the key material is nowhere in the file
    const std::vector<std::uint8_t> mk = master(), lk(key, key + 32);
    for (const std::vector<std::uint8_t>* m : {&mk, &lk})
        ck_assert(std::search(t.begin(), t.end(), m->begin(), m->end()) == t.end());
}
END_TEST

START_TEST(authenticate_after_a_write_is_refused)
{
    const std::string dir = rt::temp_dir();
    fcswarm::EventLogWriter w(dir + "/x.lcmlog");
    w.write("FCS_TEL", std::vector<std::uint8_t>(3, 0), 1);
    bool threw = false;
    try {
        w.authenticate(std::make_unique<fcswarm::LogChain>(master().data(), kToml));
    } catch (const std::logic_error&) {
        threw = true;
    }
    ck_assert(threw);
    w.close();
}
END_TEST

Suite* logchain_suite(void)
{
    Suite* s = suite_create("logchain");
    TCase* tc = tcase_create("chain");
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, the_leaves_are_the_same_vectorised_portable_and_from_the_reference);
    tcase_add_test(tc, the_chain_is_the_same_from_either_thread_and_recomputes);
    tcase_add_test(tc, authenticate_after_a_write_is_refused);
    suite_add_tcase(s, tc);
    return s;
}
