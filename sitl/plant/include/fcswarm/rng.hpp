// Portable pseudo-random numbers for the plant (gusts, SPEC E10).
//
// xoshiro256** seeded through splitmix64, Gaussian samples by Box-Muller. Written
// here rather than taken from <random> so that a seed gives the same numbers with
// every compiler and standard library: std::normal_distribution's algorithm is
// implementation-defined. Only IEEE +, *, sqrt and libm's log/cos are used.
#ifndef FCSWARM_RNG_HPP
#define FCSWARM_RNG_HPP

#include <cstdint>

namespace fcswarm {

// splitmix64 (Steele, Lea, Flood 2014): advances `state` and returns the next output.
std::uint64_t splitmix64(std::uint64_t& state);

// xoshiro256** (Blackman, Vigna 2018). A plain value type: copying it copies the stream.
class Rng {
public:
    // Stream `stream` of entity `id` under scenario seed `seed`: different (seed, id,
    // stream) triples give unrelated sequences.
    Rng(std::uint64_t seed, std::uint64_t id, std::uint64_t stream);

    std::uint64_t next_u64();
    // Uniform in [0, 1) with 53 random bits.
    double uniform();
    // Standard normal N(0, 1); each call consumes exactly two next_u64() outputs.
    double normal();

private:
    std::uint64_t s_[4];
};

// Stream numbers in use (keep them distinct).
constexpr std::uint64_t kStreamGust = 1;

}  // namespace fcswarm

#endif
