#pragma once
// The simulator's only source of randomness. std::mt19937_64 is specified bit for bit by the
// standard, but the <random> distributions are not, so the mapping to uniform and gaussian
// numbers is our own: a seed gives the same numbers with every standard library.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace mixsup::sim {

// SplitMix64 finaliser: derives independent stream seeds (scene, sensor noise, ...) from one
// user seed, so that nearby seeds do not give correlated mt19937 states.
[[nodiscard]] constexpr std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}

  // [0, 1) with 53 random bits.
  double uniform() noexcept { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  // An integer in [lo, hi] (inclusive); the tiny modulo bias of 64 random bits is irrelevant here.
  int uniform_int(int lo, int hi) noexcept {
    const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo + 1);
    return lo + static_cast<int>(gen_() % span);
  }
  bool bernoulli(double p) noexcept { return uniform() < p; }

  // Box-Muller on two uniforms; the second variate of each pair is kept for the next call.
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log stays finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(a);
    has_spare_ = true;
    return r * std::cos(a);
  }
  double normal(double mean, double sigma) noexcept { return mean + sigma * normal(); }
  // A gaussian clamped to [lo, hi]: size distributions with a spread but no absurd tails.
  double normal_clamped(double mean, double sigma, double lo, double hi) noexcept {
    const double v = normal(mean, sigma);
    return v < lo ? lo : (v > hi ? hi : v);
  }

 private:
  std::mt19937_64 gen_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace mixsup::sim
