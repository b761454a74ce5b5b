// LogLanes (log_lanes.hpp): eight keyed BLAKE2s leaves over 64-byte stripes.
#include "log_lanes.hpp"

#include <algorithm>
#include <cstring>

#include "fc_keyfile.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define FC_LANES_X86 1
#else
#define FC_LANES_X86 0
#endif

namespace fcswarm {
namespace {

constexpr std::size_t kWords = 8;  // h of one leaf

#if FC_LANES_X86
// F of RFC 7693 sec 3.2 (G of sec 3.1, the ten rounds of sec 2.7's schedule) for the
// eight leaves at once: ymm word l of every vector is leaf l's. hv[w][l] is leaf l's
// h[w]. Compresses `count` superblocks from `blocks` (leaf l's block at 64 l of each),
// none of them final; t: the bytes compressed per leaf, equal for the eight.
__attribute__((target("avx2"))) void compress_x8(std::uint32_t hv[kWords][LogLanes::kLanes], std::uint64_t* t,
                                                 const std::uint8_t* blocks, std::size_t count)
{
    const __m256i gather = _mm256_setr_epi32(0, 16, 32, 48, 64, 80, 96, 112);  // words, 64 B apart
    const __m256i rot16 = _mm256_setr_epi8(2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13,
                                           2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13);
    const __m256i rot8 = _mm256_setr_epi8(1, 2, 3, 0, 5, 6, 7, 4, 9, 10, 11, 8, 13, 14, 15, 12,
                                          1, 2, 3, 0, 5, 6, 7, 4, 9, 10, 11, 8, 13, 14, 15, 12);
    __m256i h[kWords];
    for (std::size_t w = 0; w < kWords; ++w) h[w] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(hv[w]));
#define FC_LANES_ROTR(x, n) _mm256_or_si256(_mm256_srli_epi32(x, n), _mm256_slli_epi32(x, 32 - (n)))
#define FC_LANES_G(a, b, c, d, x, y)                                              \
    do {                                                                          \
        a = _mm256_add_epi32(_mm256_add_epi32(a, b), x);                          \
        d = _mm256_shuffle_epi8(_mm256_xor_si256(d, a), rot16);                   \
        c = _mm256_add_epi32(c, d);                                               \
        b = _mm256_xor_si256(b, c);                                               \
        b = FC_LANES_ROTR(b, 12);                                                 \
        a = _mm256_add_epi32(_mm256_add_epi32(a, b), y);                          \
        d = _mm256_shuffle_epi8(_mm256_xor_si256(d, a), rot8);                    \
        c = _mm256_add_epi32(c, d);                                               \
        b = _mm256_xor_si256(b, c);                                               \
        b = FC_LANES_ROTR(b, 7);                                                  \
    } while (0)
    for (std::size_t s = 0; s < count; ++s, blocks += LogLanes::kSuper) {
        *t += FC_BLAKE2S_BLOCK;
        __m256i m[16];
        for (int i = 0; i < 16; ++i)
            m[i] = _mm256_i32gather_epi32(reinterpret_cast<const int*>(blocks + 4 * i), gather, 4);
        __m256i v0 = h[0], v1 = h[1], v2 = h[2], v3 = h[3], v4 = h[4], v5 = h[5], v6 = h[6], v7 = h[7];
        __m256i v8 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[0]));
        __m256i v9 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[1]));
        __m256i v10 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[2]));
        __m256i v11 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[3]));
        __m256i v12 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[4] ^ static_cast<std::uint32_t>(*t)));
        __m256i v13 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[5] ^ static_cast<std::uint32_t>(*t >> 32)));
        __m256i v14 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[6]));  // f0 = 0: not final
        __m256i v15 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[7]));
        for (int r = 0; r < 10; ++r) {
            const std::uint8_t* sg = fc_blake2s_sigma[r];
            FC_LANES_G(v0, v4, v8, v12, m[sg[0]], m[sg[1]]);
            FC_LANES_G(v1, v5, v9, v13, m[sg[2]], m[sg[3]]);
            FC_LANES_G(v2, v6, v10, v14, m[sg[4]], m[sg[5]]);
            FC_LANES_G(v3, v7, v11, v15, m[sg[6]], m[sg[7]]);
            FC_LANES_G(v0, v5, v10, v15, m[sg[8]], m[sg[9]]);
            FC_LANES_G(v1, v6, v11, v12, m[sg[10]], m[sg[11]]);
            FC_LANES_G(v2, v7, v8, v13, m[sg[12]], m[sg[13]]);
            FC_LANES_G(v3, v4, v9, v14, m[sg[14]], m[sg[15]]);
        }
        h[0] = _mm256_xor_si256(h[0], _mm256_xor_si256(v0, v8));
        h[1] = _mm256_xor_si256(h[1], _mm256_xor_si256(v1, v9));
        h[2] = _mm256_xor_si256(h[2], _mm256_xor_si256(v2, v10));
        h[3] = _mm256_xor_si256(h[3], _mm256_xor_si256(v3, v11));
        h[4] = _mm256_xor_si256(h[4], _mm256_xor_si256(v4, v12));
        h[5] = _mm256_xor_si256(h[5], _mm256_xor_si256(v5, v13));
        h[6] = _mm256_xor_si256(h[6], _mm256_xor_si256(v6, v14));
        h[7] = _mm256_xor_si256(h[7], _mm256_xor_si256(v7, v15));
    }
#undef FC_LANES_G
#undef FC_LANES_ROTR
    for (std::size_t w = 0; w < kWords; ++w) _mm256_storeu_si256(reinterpret_cast<__m256i*>(hv[w]), h[w]);
}
#endif

}  // namespace

bool LogLanes::cpu_vectorises()
{
#if FC_LANES_X86
    return __builtin_cpu_supports("avx2") != 0;
#else
    return false;
#endif
}

LogLanes::LogLanes(const std::uint8_t key[kKeyBytes], Impl impl)
    : simd_(impl == Impl::automatic && cpu_vectorises())
{
    std::memcpy(key_, key, kKeyBytes);
    restart();
}

LogLanes::~LogLanes()
{
    fc_keyfile_wipe(key_, sizeof key_);
    fc_keyfile_wipe(lane_, sizeof lane_);
}

void LogLanes::restart()
{
    for (std::size_t j = 0; j < kLanes; ++j) {
        fc_blake2s_state& s = lane_[j];
        (void)fc_blake2s_init(&s, kLeafBytes, key_, kKeyBytes);  // lengths are in range
        // The parameter block (RFC 7693 sec 2.8) beyond init's fanout 1, depth 1: word 0
        // fanout 8, depth 2; word 2 the node offset j; word 3 inner length 32 (node
        // depth 0). Leaf length (word 1) stays 0.
        s.h[0] ^= ((1u ^ static_cast<std::uint32_t>(kLanes)) << 16) ^ ((1u ^ 2u) << 24);
        s.h[2] ^= static_cast<std::uint32_t>(j);
        s.h[3] ^= static_cast<std::uint32_t>(kLeafBytes) << 24;
    }
    pos_ = 0;
}

// At a superblock boundary every leaf holds one full block that is not compressed yet
// (its key block, or its last stripe): fc_blake2s compresses a block only once more
// input follows. `count` (>= 1) more superblocks follow, so those eight blocks and
// superblocks 0 .. count - 2 are compressed here, and superblock count - 1 is held.
void LogLanes::absorb_superblocks(const std::uint8_t* p, std::size_t count)
{
#if FC_LANES_X86
    alignas(32) std::uint32_t hv[kWords][kLanes];
    alignas(32) std::uint8_t held[kSuper];
    const std::uint64_t t0 = lane_[0].t[0] | static_cast<std::uint64_t>(lane_[0].t[1]) << 32;
    for (std::size_t j = 0; j < kLanes; ++j) {
        for (std::size_t w = 0; w < kWords; ++w) hv[w][j] = lane_[j].h[w];
        std::memcpy(held + j * kStripe, lane_[j].buf, kStripe);
    }
    std::uint64_t t = t0;
    compress_x8(hv, &t, held, 1);
    compress_x8(hv, &t, p, count - 1);
    const std::uint8_t* last = p + (count - 1) * kSuper;
    for (std::size_t j = 0; j < kLanes; ++j) {
        for (std::size_t w = 0; w < kWords; ++w) lane_[j].h[w] = hv[w][j];
        lane_[j].t[0] = static_cast<std::uint32_t>(t);
        lane_[j].t[1] = static_cast<std::uint32_t>(t >> 32);
        std::memcpy(lane_[j].buf, last + j * kStripe, kStripe);
    }
    fc_keyfile_wipe(hv, sizeof hv);
    fc_keyfile_wipe(held, sizeof held);
#else
    (void)p;
    (void)count;
#endif
}

void LogLanes::absorb(const std::uint8_t* p, std::size_t n)
{
    while (n > 0) {
        const std::size_t off = static_cast<std::size_t>(pos_ % kSuper);
        if (simd_ && off == 0 && n >= kSuper) {
            bool ready = true;  // every leaf one full block held, all at the same count
            for (std::size_t j = 0; j < kLanes; ++j)
                ready = ready && lane_[j].used == FC_BLAKE2S_BLOCK && lane_[j].t[0] == lane_[0].t[0] &&
                        lane_[j].t[1] == lane_[0].t[1];
            if (ready) {
                const std::size_t count = n / kSuper;
                absorb_superblocks(p, count);
                p += count * kSuper;
                n -= count * kSuper;
                pos_ += count * kSuper;
                continue;
            }
        }
        const std::size_t k = std::min(n, kStripe - off % kStripe);  // to the end of this stripe
        fc_blake2s_update(&lane_[off / kStripe], p, k);
        p += k;
        n -= k;
        pos_ += k;
    }
}

void LogLanes::finish(std::uint8_t out[kDigestBytes])
{
    for (std::size_t j = 0; j < kLanes; ++j) fc_blake2s_final(&lane_[j], out + j * kLeafBytes);
    restart();
}

}  // namespace fcswarm
