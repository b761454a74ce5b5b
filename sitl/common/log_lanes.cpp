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
// eight leaves at once: ymm word l of every vector is leaf l's. Compresses `count`
// superblocks from `blocks` (leaf l's block at 64 l of each), adding `step` to every
// leaf's counter before each (64 for whole blocks; 0 when the caller set the counters
// and final flags of a last block). ROTR16/12/8/7 are BLAKE2s's rotations.
#define FC_LANES_COMPRESS_BODY(ROTR16, ROTR12, ROTR8, ROTR7)                                               \
    const __m256i gather = _mm256_setr_epi32(0, 16, 32, 48, 64, 80, 96, 112); /* words 64 B apart */      \
    __m256i h[kWords];                                                                                     \
    for (std::size_t w = 0; w < kWords; ++w) h[w] = _mm256_load_si256(reinterpret_cast<const __m256i*>(x.h[w])); \
    __m256i t0 = _mm256_load_si256(reinterpret_cast<const __m256i*>(x.t0));                              \
    __m256i t1 = _mm256_load_si256(reinterpret_cast<const __m256i*>(x.t1));                              \
    const __m256i f0 = _mm256_load_si256(reinterpret_cast<const __m256i*>(x.f0));                        \
    const __m256i inc = _mm256_set1_epi32(static_cast<int>(step));                                       \
    const __m256i sign = _mm256_set1_epi32(static_cast<int>(0x80000000u));                               \
    for (std::size_t s = 0; s < count; ++s, blocks += LogLanes::kSuper) {                                  \
        const __m256i before = t0;                                                                         \
        t0 = _mm256_add_epi32(t0, inc);                                                                    \
        /* carry into t1 where t0 wrapped: unsigned t0 < before, as a signed compare */                   \
        t1 = _mm256_sub_epi32(t1, _mm256_cmpgt_epi32(_mm256_xor_si256(before, sign),                      \
                                                     _mm256_xor_si256(t0, sign)));                         \
        __m256i m[16];                                                                                     \
        for (int i = 0; i < 16; ++i)                                                                       \
            m[i] = _mm256_i32gather_epi32(reinterpret_cast<const int*>(blocks + 4 * i), gather, 4);         \
        __m256i v0 = h[0], v1 = h[1], v2 = h[2], v3 = h[3], v4 = h[4], v5 = h[5], v6 = h[6], v7 = h[7];   \
        __m256i v8 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[0]));                               \
        __m256i v9 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[1]));                               \
        __m256i v10 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[2]));                              \
        __m256i v11 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[3]));                              \
        __m256i v12 = _mm256_xor_si256(_mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[4])), t0);        \
        __m256i v13 = _mm256_xor_si256(_mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[5])), t1);        \
        __m256i v14 = _mm256_xor_si256(_mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[6])), f0);        \
        __m256i v15 = _mm256_set1_epi32(static_cast<int>(fc_blake2s_iv[7]));                              \
        for (int r = 0; r < 10; ++r) {                                                                     \
            const std::uint8_t* sg = fc_blake2s_sigma[r];                                                  \
            FC_LANES_G(v0, v4, v8, v12, m[sg[0]], m[sg[1]]);                                               \
            FC_LANES_G(v1, v5, v9, v13, m[sg[2]], m[sg[3]]);                                               \
            FC_LANES_G(v2, v6, v10, v14, m[sg[4]], m[sg[5]]);                                              \
            FC_LANES_G(v3, v7, v11, v15, m[sg[6]], m[sg[7]]);                                              \
            FC_LANES_G(v0, v5, v10, v15, m[sg[8]], m[sg[9]]);                                              \
            FC_LANES_G(v1, v6, v11, v12, m[sg[10]], m[sg[11]]);                                            \
            FC_LANES_G(v2, v7, v8, v13, m[sg[12]], m[sg[13]]);                                             \
            FC_LANES_G(v3, v4, v9, v14, m[sg[14]], m[sg[15]]);                                             \
        }                                                                                                  \
        h[0] = _mm256_xor_si256(h[0], _mm256_xor_si256(v0, v8));                                          \
        h[1] = _mm256_xor_si256(h[1], _mm256_xor_si256(v1, v9));                                          \
        h[2] = _mm256_xor_si256(h[2], _mm256_xor_si256(v2, v10));                                         \
        h[3] = _mm256_xor_si256(h[3], _mm256_xor_si256(v3, v11));                                         \
        h[4] = _mm256_xor_si256(h[4], _mm256_xor_si256(v4, v12));                                         \
        h[5] = _mm256_xor_si256(h[5], _mm256_xor_si256(v5, v13));                                         \
        h[6] = _mm256_xor_si256(h[6], _mm256_xor_si256(v6, v14));                                         \
        h[7] = _mm256_xor_si256(h[7], _mm256_xor_si256(v7, v15));                                         \
    }                                                                                                      \
    for (std::size_t w = 0; w < kWords; ++w) _mm256_store_si256(reinterpret_cast<__m256i*>(x.h[w]), h[w]); \
    _mm256_store_si256(reinterpret_cast<__m256i*>(x.t0), t0);                                             \
    _mm256_store_si256(reinterpret_cast<__m256i*>(x.t1), t1)

#define FC_LANES_G(a, b, c, d, mx, my)                   \
    do {                                                 \
        a = _mm256_add_epi32(_mm256_add_epi32(a, b), mx); \
        d = ROT16(_mm256_xor_si256(d, a));               \
        c = _mm256_add_epi32(c, d);                      \
        b = ROT12(_mm256_xor_si256(b, c));               \
        a = _mm256_add_epi32(_mm256_add_epi32(a, b), my); \
        d = ROT8(_mm256_xor_si256(d, a));                \
        c = _mm256_add_epi32(c, d);                      \
        b = ROT7(_mm256_xor_si256(b, c));                \
    } while (0)

// AVX2: 16 and 8 as byte shuffles, 12 and 7 as two shifts and an or.
#define FC_LANES_SHIFTROT(x, n) _mm256_or_si256(_mm256_srli_epi32(x, n), _mm256_slli_epi32(x, 32 - (n)))
__attribute__((target("avx2"))) void compress_avx2(LogLanes::Wide& x, const std::uint8_t* blocks, std::size_t count,
                                                   std::uint32_t step)
{
    const __m256i r16 = _mm256_setr_epi8(2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13,
                                         2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13);
    const __m256i r8 = _mm256_setr_epi8(1, 2, 3, 0, 5, 6, 7, 4, 9, 10, 11, 8, 13, 14, 15, 12,
                                        1, 2, 3, 0, 5, 6, 7, 4, 9, 10, 11, 8, 13, 14, 15, 12);
#define ROT16(x) _mm256_shuffle_epi8(x, r16)
#define ROT12(x) FC_LANES_SHIFTROT(x, 12)
#define ROT8(x) _mm256_shuffle_epi8(x, r8)
#define ROT7(x) FC_LANES_SHIFTROT(x, 7)
    FC_LANES_COMPRESS_BODY(ROT16, ROT12, ROT8, ROT7);
#undef ROT16
#undef ROT12
#undef ROT8
#undef ROT7
}

// AVX-512VL: one rotate instruction each, and 32 registers (no spills of the 16 words).
__attribute__((target("avx2,avx512f,avx512vl"))) void compress_avx512(LogLanes::Wide& x, const std::uint8_t* blocks,
                                                                      std::size_t count, std::uint32_t step)
{
#define ROT16(x) _mm256_ror_epi32(x, 16)
#define ROT12(x) _mm256_ror_epi32(x, 12)
#define ROT8(x) _mm256_ror_epi32(x, 8)
#define ROT7(x) _mm256_ror_epi32(x, 7)
    FC_LANES_COMPRESS_BODY(ROT16, ROT12, ROT8, ROT7);
#undef ROT16
#undef ROT12
#undef ROT8
#undef ROT7
}
#undef FC_LANES_G
#undef FC_LANES_SHIFTROT
#undef FC_LANES_COMPRESS_BODY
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
{
#if FC_LANES_X86
    if (impl != Impl::portable && cpu_vectorises())
        compress_ = impl == Impl::automatic && __builtin_cpu_supports("avx512vl") ? compress_avx512 : compress_avx2;
#else
    (void)impl;
#endif
    std::memcpy(key_, key, kKeyBytes);
    restart();
}

const char* LogLanes::variant() const
{
#if FC_LANES_X86
    if (compress_ == compress_avx512) return "avx512vl";
    if (compress_ == compress_avx2) return "avx2";
#endif
    return "portable";
}

LogLanes::~LogLanes()
{
    fc_keyfile_wipe(key_, sizeof key_);
    fc_keyfile_wipe(lane_, sizeof lane_);
    fc_keyfile_wipe(&wide_, sizeof wide_);
    fc_keyfile_wipe(held_, sizeof held_);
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
        // the same start side by side: init holds the key block, not compressed yet
        for (std::size_t w = 0; w < kWords; ++w) wide_.h[w][j] = s.h[w];
        wide_.t0[j] = wide_.t1[j] = wide_.f0[j] = 0;
        std::memcpy(held_ + j * kStripe, s.buf, kStripe);
    }
    pos_ = 0;
    pend_n_ = 0;
}

void LogLanes::absorb(const std::uint8_t* p, std::size_t n)
{
    if (compress_)
        absorb_wide(p, n);
    else
        absorb_portable(p, n);
    pos_ += n;
}

void LogLanes::absorb_portable(const std::uint8_t* p, std::size_t n)
{
    std::uint64_t pos = pos_;
    while (n > 0) {
        const std::size_t off = static_cast<std::size_t>(pos % kSuper);
        const std::size_t k = std::min(n, kStripe - off % kStripe);  // to the end of this stripe
        fc_blake2s_update(&lane_[off / kStripe], p, k);
        p += k;
        n -= k;
        pos += k;
    }
}

// `count` (>= 1) whole superblocks follow the held one: the held blocks and superblocks
// 0 .. count - 2 are compressed, superblock count - 1 is held.
void LogLanes::hold(const std::uint8_t* super, std::size_t count)
{
    compress_(wide_, held_, 1, FC_BLAKE2S_BLOCK);
    compress_(wide_, super, count - 1, FC_BLAKE2S_BLOCK);
    std::memcpy(held_, super + (count - 1) * kSuper, kSuper);
}

void LogLanes::absorb_wide(const std::uint8_t* p, std::size_t n)
{
    if (pend_n_ > 0) {  // complete the waiting superblock first
        const std::size_t k = std::min(n, kSuper - pend_n_);
        std::memcpy(pend_ + pend_n_, p, k);
        pend_n_ += k;
        p += k;
        n -= k;
        if (pend_n_ < kSuper) return;
        hold(pend_, 1);
        pend_n_ = 0;
    }
    if (n >= kSuper) {
        const std::size_t count = n / kSuper;
        hold(p, count);
        p += count * kSuper;
        n -= count * kSuper;
    }
    std::memcpy(pend_, p, n);
    pend_n_ = n;
}

// The message ends with the held superblock and pend_n_ (0 .. 511) more bytes: leaves
// j < q = ceil(pend_n_ / 64) compress their held block and end with their part of the
// tail; the others end with their held block.
void LogLanes::finish_wide(std::uint8_t out[kDigestBytes])
{
    const std::size_t q = (pend_n_ + kStripe - 1) / kStripe;
    if (q > 0) {
        Wide all = wide_;
        compress_(all, held_, 1, FC_BLAKE2S_BLOCK);
        for (std::size_t j = 0; j < q; ++j) {
            for (std::size_t w = 0; w < kWords; ++w) wide_.h[w][j] = all.h[w][j];
            wide_.t0[j] = all.t0[j];
            wide_.t1[j] = all.t1[j];
        }
        fc_keyfile_wipe(&all, sizeof all);
    }
    alignas(32) std::uint8_t last[kSuper];
    for (std::size_t j = 0; j < kLanes; ++j) {
        std::size_t len = kStripe;  // the held block
        const std::uint8_t* from = held_ + j * kStripe;
        if (j < q) {
            len = std::min(kStripe, pend_n_ - j * kStripe);
            from = pend_ + j * kStripe;
        }
        std::memcpy(last + j * kStripe, from, len);
        std::memset(last + j * kStripe + len, 0, kStripe - len);
        const std::uint32_t before = wide_.t0[j];
        wide_.t0[j] += static_cast<std::uint32_t>(len);
        wide_.t1[j] += wide_.t0[j] < before;
        wide_.f0[j] = 0xFFFFFFFFu;
    }
    compress_(wide_, last, 1, 0);
    for (std::size_t j = 0; j < kLanes; ++j)
        for (std::size_t i = 0; i < kLeafBytes; ++i)
            out[j * kLeafBytes + i] = static_cast<std::uint8_t>(wide_.h[i / 4][j] >> (8u * (i % 4)));
    fc_keyfile_wipe(last, sizeof last);
}

void LogLanes::finish(std::uint8_t out[kDigestBytes])
{
    if (compress_) {
        finish_wide(out);
    } else {
        for (std::size_t j = 0; j < kLanes; ++j) fc_blake2s_final(&lane_[j], out + j * kLeafBytes);
    }
    restart();
}

}  // namespace fcswarm
