#pragma once
// Seeded randomness for labels. std::mt19937_64 is specified bit for bit; the mappings to
// uniform, integer and normal values are our own (not std::*_distribution, whose output each
// standard library defines differently), so a seed gives the same labels on every platform.

#include <cstdint>
#include <random>
#include <vector>

namespace mixsup::labels {

using Rng = std::mt19937_64;

// The independent random streams of a label set. Each (seed, stream, index) gets its own
// generator, so the noise of one object does not depend on which other objects became boxes.
enum class Stream : std::uint64_t {
  object_budget = 1,  // which objects get boxes
  frame_budget = 2,   // which frames get boxes (10 %-frames baseline)
  cluster = 3,        // the coarse-label noise of one object; index = frame << 32 | object
};

[[nodiscard]] std::uint64_t derive_seed(std::uint64_t seed, Stream stream,
                                        std::uint64_t index) noexcept;
[[nodiscard]] Rng make_rng(std::uint64_t seed, Stream stream, std::uint64_t index = 0) noexcept;

[[nodiscard]] double uniform01(Rng& rng) noexcept;                      // [0, 1)
[[nodiscard]] double uniform(Rng& rng, double lo, double hi) noexcept;  // [lo, hi)
// Uniform in [0, n) without modulo bias; n > 0.
[[nodiscard]] std::uint64_t uniform_index(Rng& rng, std::uint64_t n) noexcept;
[[nodiscard]] double standard_normal(Rng& rng) noexcept;  // Box-Muller

// k distinct values of [0, n), uniformly (partial Fisher-Yates), returned in ascending order.
[[nodiscard]] std::vector<std::size_t> sample_without_replacement(std::size_t n, std::size_t k,
                                                                  Rng& rng);

}  // namespace mixsup::labels
