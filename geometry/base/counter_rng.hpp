// Counter-based random numbers: value i of stream s under seed S is a pure function of (S, s, i),
// so parallel loops give the same numbers whatever the thread count or schedule.
// Generator: SplitMix64 finaliser (Steele, Lea & Flood 2014) over a mixed counter. Thread-safe.
#pragma once

#include <cstdint>

namespace qsphere {

inline constexpr const char* kCounterRngName = "splitmix64-counter/1";

/// SplitMix64 output function of one 64-bit state.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// 64 random bits for (seed, stream, index).
constexpr std::uint64_t counter_bits(std::uint64_t seed, std::uint64_t stream, std::uint64_t i) {
  return splitmix64(splitmix64(splitmix64(seed) ^ stream) ^ i);
}

/// Uniform double in [0, 1) with 53 random bits for (seed, stream, index).
constexpr double counter_uniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t i) {
  return static_cast<double>(counter_bits(seed, stream, i) >> 11) * 0x1.0p-53;
}

}  // namespace qsphere
