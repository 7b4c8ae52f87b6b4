// Seeded random streams. Every random draw in radsearch goes through an Rng made here,
// so that a run, a test and a benchmark repeat exactly for the same seed.
#ifndef RADSEARCH_MODELS_SIM_RANDOM_H_
#define RADSEARCH_MODELS_SIM_RANDOM_H_

#include <cstdint>
#include <random>

namespace radsearch {

using Rng = std::mt19937_64;

// A well-mixed seed for sub-stream `stream` of `seed` (SplitMix64 finaliser), so that
// e.g. episode i of an evaluation gets the same source for every policy.
inline std::uint64_t DeriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

inline Rng MakeRng(std::uint64_t seed, std::uint64_t stream = 0) {
  return Rng(DeriveSeed(seed, stream));
}

// Uniform double in [lo, hi).
inline double UniformReal(Rng& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// Uniform integer in [lo, hi] (both inclusive).
inline int UniformInt(Rng& rng, int lo, int hi) {
  return std::uniform_int_distribution<int>(lo, hi)(rng);
}

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_SIM_RANDOM_H_
