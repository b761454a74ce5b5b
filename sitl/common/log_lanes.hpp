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
// word of all eight (x86 hosts that have AVX2; chosen at run time). Everything else (a
// message's head and tail, hosts without AVX2, LogLanes::Impl::portable) goes through
// the firmware's fc_blake2s, block by block: the same bytes, which
// tests/sitl/runtime/test_loglanes.cpp checks for both paths over random cuts.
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
    enum class Impl { automatic, portable };

    // key: kKeyBytes. automatic: AVX2 where the CPU has it, else portable.
    LogLanes(const std::uint8_t key[kKeyBytes], Impl impl = Impl::automatic);
    ~LogLanes();  // wipes the key and the leaves
    LogLanes(const LogLanes&) = delete;
    LogLanes& operator=(const LogLanes&) = delete;

    void absorb(const std::uint8_t* p, std::size_t n);
    // The eight leaf digests in leaf order, then a new message begins.
    void finish(std::uint8_t out[kDigestBytes]);
    bool vectorised() const { return simd_; }
    // Whether Impl::automatic vectorises on this CPU.
    static bool cpu_vectorises();

private:
    void restart();
    void absorb_superblocks(const std::uint8_t* p, std::size_t count);
    fc_blake2s_state lane_[kLanes];
    std::uint8_t key_[kKeyBytes];
    std::uint64_t pos_ = 0;  // bytes of this message so far
    bool simd_;
};

}  // namespace fcswarm

#endif
