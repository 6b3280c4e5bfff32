#pragma once
// Parameter initialisation. Every draw comes from a seeded std::mt19937_64 mapped to uniform
// and normal numbers by our own formulas (not std::*_distribution), so a seed gives the same
// weights on every platform, the aarch64 build included.

#include <cstddef>
#include <cstdint>
#include <random>
#include <span>

namespace mixsup::train {

// fan_in of each layer's weights (the number of inputs one output sums over).
[[nodiscard]] constexpr std::size_t fan_in_linear(std::size_t in_c) noexcept {
  return in_c;
}
[[nodiscard]] constexpr std::size_t fan_in_conv2d(std::size_t kernel, std::size_t in_c) noexcept {
  return kernel * kernel * in_c;
}
// Each output pixel of a kernel == stride transposed convolution sums over in_c inputs.
[[nodiscard]] constexpr std::size_t fan_in_conv_transpose2d(std::size_t in_c) noexcept {
  return in_c;
}

// Kaiming (He) for ReLU networks, gain sqrt(2) unless told otherwise:
//   normal:  w ~ N(0, std^2), std = gain / sqrt(fan_in)
//   uniform: w ~ U(-bound, bound), bound = gain * sqrt(3 / fan_in) (the same variance).
// Throws TrainError for fan_in == 0 or a gain <= 0.
void kaiming_normal(std::span<float> weights, std::size_t fan_in, std::uint64_t seed,
                    double gain = 1.4142135623730951);
void kaiming_uniform(std::span<float> weights, std::size_t fan_in, std::uint64_t seed,
                     double gain = 1.4142135623730951);

// A constant, e.g. 0 for ordinary biases or -2.19 = -log((1 - 0.1) / 0.1) for heatmap logits so
// the first predictions sit at a 0.1 foreground prior instead of 0.5.
void constant_init(std::span<float> values, float value) noexcept;

// Bias for a sigmoid output with a given initial foreground probability: -log((1 - p) / p).
[[nodiscard]] float prior_bias(double probability);

// The underlying draws, exposed for tests: uniform in [0, 1) with 53 bits; standard normal by
// Box-Muller on two such draws (1 - u keeps the log away from 0).
class SeededRandom {
 public:
  explicit SeededRandom(std::uint64_t seed) noexcept;
  [[nodiscard]] double uniform() noexcept;
  [[nodiscard]] double normal() noexcept;

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;  // Box-Muller makes two normals per pair of draws
  bool has_spare_ = false;
};

}  // namespace mixsup::train
