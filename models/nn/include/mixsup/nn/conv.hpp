#pragma once
// 2-D convolution and transposed convolution on NHWC maps.
//
// Weights (as the frozen-weights file stores them):
//   conv2d           [kernel][kernel][in_c][out_c]   (HWIO: out_c fastest)
//   conv_transpose2d [in_c][kernel][kernel][out_c]   (kernel == stride)
//   bias             [out_c], or empty for none (a batch norm follows in training)
// The activation is fused into the epilogue while the output block is still in cache; the
// trainer asks for none and applies batch norm and ReLU as separate layers.

#include <cstddef>
#include <span>

#include "mixsup/nn/plan.hpp"
#include "mixsup/nn/status.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn {

enum class Activation : std::uint8_t { none, relu };

// Which dimension Eigen's micro-kernel runs along: output channels (C = W * patches, written
// straight into the NHWC output) or output pixels (C^T = patches^T * W^T into a block buffer,
// then transposed into place). automatic is channels, the faster on this host (see conv.cpp).
enum class GemmOrientation : std::uint8_t { automatic, channels, pixels };

struct Conv2dParams {
  int kernel = 3;  // 1 or 3 (any odd or even size up to 7 works; the detector uses 1 and 3)
  int stride = 1;  // 1 or 2
  int pad = 1;     // zero padding on every side
  Activation activation = Activation::none;
  // Output pixels per im2col block; 0 picks the default (see conv.cpp). Exposed for the bench.
  std::ptrdiff_t block_pixels = 0;
  GemmOrientation orientation = GemmOrientation::automatic;  // exposed for the bench
};

struct ConvWeights {
  std::span<const float> weight;
  std::span<const float> bias;  // empty: no bias
};

// input {n, h, w, in_c} -> output {n, (h + 2 pad - kernel) / stride + 1, ..., out_c}.
[[nodiscard]] LayerPlan plan_conv2d(const Conv2dParams& params, Shape input,
                                    std::ptrdiff_t out_channels) noexcept;

[[nodiscard]] Status conv2d(const Conv2dParams& params, ConstTensor input, ConvWeights weights,
                            Tensor output, std::span<float> scratch) noexcept;

// The same convolution restricted to output rows [row_begin, row_end) of every image: two
// threads with their own scratch can each compute a band of one map (no shared state).
[[nodiscard]] Status conv2d_rows(const Conv2dParams& params, ConstTensor input, ConvWeights weights,
                                 Tensor output, std::span<float> scratch, std::ptrdiff_t row_begin,
                                 std::ptrdiff_t row_end) noexcept;

struct ConvTranspose2dParams {
  int stride = 2;  // == kernel; 1, 2 or 4 in the detector (1 is a 1x1 convolution)
  Activation activation = Activation::none;
};

// input {n, h, w, in_c} -> output {n, h * stride, w * stride, out_c}.
[[nodiscard]] LayerPlan plan_conv_transpose2d(const ConvTranspose2dParams& params, Shape input,
                                              std::ptrdiff_t out_channels) noexcept;

[[nodiscard]] Status conv_transpose2d(const ConvTranspose2dParams& params, ConstTensor input,
                                      ConvWeights weights, Tensor output,
                                      std::span<float> scratch) noexcept;

}  // namespace mixsup::nn
