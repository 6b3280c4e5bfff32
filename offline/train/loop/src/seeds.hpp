#pragma once
// Independent seeds for (run, purpose, index): the training loop's streams (epoch order, each
// sample's augmentation, the second stage's order and proposal sampling).
#include <cstdint>

namespace mixsup::train::detail {

// SplitMix64 finaliser.
inline std::uint64_t mix(std::uint64_t seed, std::uint64_t a, std::uint64_t b) noexcept {
  std::uint64_t z = seed ^ (a * 0x9E3779B97F4A7C15ULL) ^ (b + 0xBF58476D1CE4E5B9ULL + (a << 7));
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace mixsup::train::detail
