// LogLanes: the eight-leaf keyed BLAKE2s of the log's authentication chain (PROTOCOL.md
// "Log authentication", LogChain in run_io.hpp). One message is cut in 64-byte stripes;
// stripe i goes to leaf i mod 8, and leaf j is BLAKE2s-256 keyed with the log key and
// with the tree parameters of the BLAKE2 paper (sec 2.10; RFC 7693 sec 2.8's parameter
// block): fanout 8, depth 2, leaf length 0, node offset j, node depth 0, inner length 32.
// Python's hashlib.blake2s(key=K, fanout=8, depth=2, node_offset=j, inner_size=32)
// computes the same leaves (tools/fcswarm/logauth.py).
//
// Why eight leaves: one BLAKE2s chain over every byte of the log cost 1,340 instructions
// per 64-byte block, 22,040 instructions per UAV-step of a full 12-UAV log, the critical
// path of the batch. Eight independent leaves let one AVX2 instruction work on the same
// word of all eight (x86 hosts with AVX2, or AVX-512VL's rotates and 32 registers;
// chosen at run time), the final blocks included. Hosts without AVX2 and
// LogLanes::Impl::portable feed each leaf to the firmware's fc_blake2s: the same bytes,
// which tests/sitl/runtime/test_logchain.cpp checks for both paths over random cuts.
#ifndef FCSWARM_LOG_LANES_HPP
#define FCSWARM_LOG_LANES_HPP

#include <cstddef>
#include <cstdint>

#include "fc_blake2s.h"

namespace fcswarm {

class LogLanes {
public:
    static constexpr std::size_t kLanes = 8;
    static constexpr std::size_t kStripe = FC_BLAKE2S_BLOCK;       // bytes per stripe
    static constexpr std::size_t kSuper = kLanes * kStripe;        // one stripe of each leaf
    static constexpr std::size_t kLeafBytes = 32;                  // a leaf's digest
    static constexpr std::size_t kDigestBytes = kLanes * kLeafBytes;
    static constexpr std::size_t kKeyBytes = 32;
    // automatic: AVX-512VL, else AVX2, else portable; avx2: AVX2 where the CPU has it
    // (the tests run each variant the CPU has), else portable.
    enum class Impl { automatic, avx2, portable };

    // key: kKeyBytes.
    LogLanes(const std::uint8_t key[kKeyBytes], Impl impl = Impl::automatic);
    ~LogLanes();  // wipes the key and the leaves
    LogLanes(const LogLanes&) = delete;
    LogLanes& operator=(const LogLanes&) = delete;

    void absorb(const std::uint8_t* p, std::size_t n);
    // The eight leaf digests in leaf order, then a new message begins.
    void finish(std::uint8_t out[kDigestBytes]);
    bool vectorised() const { return compress_ != nullptr; }
    const char* variant() const;  // "avx512vl", "avx2" or "portable"
    // Whether Impl::automatic vectorises on this CPU.
    static bool cpu_vectorises();

    // The eight leaves side by side: h[w][l] is leaf l's h[w]; t[l], f0[l] its counter
    // and final flag for the next compression.
    struct Wide {
        alignas(32) std::uint32_t h[8][kLanes];
        alignas(32) std::uint32_t t0[kLanes], t1[kLanes], f0[kLanes];
    };

private:
    void restart();
    void absorb_portable(const std::uint8_t* p, std::size_t n);
    void absorb_wide(const std::uint8_t* p, std::size_t n);
    void finish_wide(std::uint8_t out[kDigestBytes]);
    void hold(const std::uint8_t* super, std::size_t count);
    fc_blake2s_state lane_[kLanes];  // Impl::portable, and the leaves' initial h
    std::uint8_t key_[kKeyBytes];
    std::uint64_t pos_ = 0;  // bytes of this message so far
    // vectorised: fc_blake2s compresses a block only once more input follows, so the
    // last whole superblock is held (at first, the key blocks), and a partial one waits
    Wide wide_;
    alignas(32) std::uint8_t held_[kSuper];
    alignas(32) std::uint8_t pend_[kSuper];
    std::size_t pend_n_ = 0;
    void (*compress_)(Wide&, const std::uint8_t*, std::size_t, std::uint32_t) = nullptr;
};

}  // namespace fcswarm

#endif
