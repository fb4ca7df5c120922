// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators", 2014): the
// project's one integer mixer. Every seeded stream (the simulator's noise, training's shuffles,
// the samplers, collection and the experiment suite's per-run keys) steps and mixes with these
// functions, so the same seed gives the same numbers on every platform and in every library.
// Each user keeps its own distributions on top (uniform, normal): their draws are part of what
// the seeds reproduce.
#pragma once

#include <cstdint>

namespace roachlab::core {

inline constexpr std::uint64_t kSplitMix64Gamma = 0x9E3779B97F4A7C15ULL;

// The output function (three xor-shift-multiply rounds).
constexpr std::uint64_t splitmix64_finalize(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// One step of the generator: advances `state` and returns the next output.
constexpr std::uint64_t splitmix64_next(std::uint64_t& state) {
  return splitmix64_finalize(state += kSplitMix64Gamma);
}

// A stateless hash of x (the first output of a generator seeded with x): derives keys and seeds.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  return splitmix64_finalize(x + kSplitMix64Gamma);
}

}  // namespace roachlab::core
