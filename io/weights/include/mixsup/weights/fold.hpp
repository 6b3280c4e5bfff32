#pragma once
// Export-time batch-norm folding: a layer followed by inference batch norm
//   y = (x * W + b - mean) / sqrt(var + eps) * gamma + beta
// becomes one layer with W' = W * s and b' = (b - mean) * s + beta, s = gamma / sqrt(var + eps),
// per output channel. Every weight layout of mixsup/nn keeps the output channel fastest
// (conv2d HWIO, conv_transpose2d [in][k][k][out], linear [in][out]), so one function folds all.

#include <span>

#include "mixsup/weights/error.hpp"

namespace mixsup::weights {

struct BatchNormParams {
  std::span<const float> gamma;         // [out_c]
  std::span<const float> beta;          // [out_c]
  std::span<const float> running_mean;  // [out_c]
  std::span<const float> running_var;   // [out_c], >= 0
  float epsilon = 1e-3F;
};

// weight: the layer's weights, size a multiple of out_c (out_c = gamma.size()), folded in
// place. bias_in: the layer's bias or empty for none. bias_out: [out_c], may alias bias_in.
// Arithmetic in double, so the folded layer differs from layer + BN by float rounding only.
[[nodiscard]] Error fold_batch_norm_into(std::span<float> weight, std::span<const float> bias_in,
                                         const BatchNormParams& bn, std::span<float> bias_out);

}  // namespace mixsup::weights
