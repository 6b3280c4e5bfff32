#pragma once
// Helpers shared by the kernels; not part of the library's interface.

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <functional>
#include <span>

#include <Eigen/Core>

#include "mixsup/nn/conv.hpp"

namespace mixsup::nn::detail {

using ArrayMap = Eigen::Map<Eigen::ArrayXf>;
using ConstArrayMap = Eigen::Map<const Eigen::ArrayXf>;

template <typename A, typename B>
[[nodiscard]] bool overlaps(std::span<A> a, std::span<B> b) noexcept {
  if (a.empty() || b.empty()) {
    return false;
  }
  const std::less<const void*> before;
  const void* a_end = a.data() + a.size();
  const void* b_end = b.data() + b.size();
  return before(a.data(), b_end) && before(b.data(), a_end);
}

// Starts each of `columns` output columns of `channels` floats at the bias (or 0), so the GEMM
// accumulates onto it and the bias costs no extra pass.
inline void fill_bias(float* out, std::ptrdiff_t columns, std::ptrdiff_t channels,
                      std::span<const float> bias) noexcept {
  if (bias.empty()) {
    std::fill(out, out + columns * channels, 0.0F);
    return;
  }
  for (std::ptrdiff_t j = 0; j < columns; ++j) {
    std::memcpy(out + j * channels, bias.data(),
                static_cast<std::size_t>(channels) * sizeof(float));
  }
}

// The same for a channels-major block: row j of `channels` rows of `columns` floats.
inline void fill_bias_transposed(float* out, std::ptrdiff_t columns, std::ptrdiff_t channels,
                                 std::span<const float> bias) noexcept {
  for (std::ptrdiff_t c = 0; c < channels; ++c) {
    std::fill(out + c * columns, out + (c + 1) * columns,
              bias.empty() ? 0.0F : bias[static_cast<std::size_t>(c)]);
  }
}

inline void apply_activation(Activation activation, float* data, std::ptrdiff_t count) noexcept {
  if (activation == Activation::relu) {
    ArrayMap a(data, count);
    a = a.max(0.0F);
  }
}

}  // namespace mixsup::nn::detail
