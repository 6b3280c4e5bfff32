#pragma once
// Per-row layers. A tensor's rows are its n*h*w positions (points, pillars or pixels) and its
// channels are c, so the same kernels serve point matrices {rows, 1, 1, c} and NHWC maps.
// In-place calls (output == input) are allowed for batch norm and the activations; linear and
// concatenation need an output separate from their inputs.

#include <cstddef>
#include <span>

#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/plan.hpp"
#include "mixsup/nn/status.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn {

// out[r, :] = in[r, :] * W + b, W stored [in_c][out_c] (out_c fastest, the layout of a 1x1
// convolution), bias [out_c] or empty.
[[nodiscard]] LayerPlan plan_linear(Shape input, std::ptrdiff_t out_channels) noexcept;
[[nodiscard]] Status linear(ConstTensor input, ConvWeights weights, Tensor output,
                            std::span<float> scratch,
                            Activation activation = Activation::none) noexcept;

// Per-channel statistics over all rows of a batch, as training computes them. var is the
// biased (1/rows) batch variance, the one the normalisation divides by; a trainer that keeps
// running averages applies its own rows/(rows-1) correction. Backward needs mean and var
// (x-hat and 1/sqrt(var + eps) follow from them).
struct BatchNormStats {
  std::span<float> mean;  // [c]
  std::span<float> var;   // [c]
};

// Training form: out = (in - mean) / sqrt(var + eps) * gamma + beta with the batch's own mean
// and variance (accumulated in double, two passes), written to `stats`. rows must be >= 1.
[[nodiscard]] Status batch_norm_train(ConstTensor input, std::span<const float> gamma,
                                      std::span<const float> beta, float epsilon, Tensor output,
                                      BatchNormStats stats) noexcept;

// Inference form after folding: out = in * scale + shift per channel.
[[nodiscard]] Status batch_norm_inference(ConstTensor input, std::span<const float> scale,
                                          std::span<const float> shift, Tensor output,
                                          Activation activation = Activation::none) noexcept;

// scale = gamma / sqrt(var + eps), shift = beta - mean * scale (in double).
[[nodiscard]] Status fold_batch_norm(std::span<const float> gamma, std::span<const float> beta,
                                     std::span<const float> mean, std::span<const float> var,
                                     float epsilon, std::span<float> scale,
                                     std::span<float> shift) noexcept;

[[nodiscard]] Status relu(ConstTensor input, Tensor output) noexcept;
// 1 / (1 + exp(-x)), saturating to 0 and 1 without overflow.
[[nodiscard]] Status sigmoid(ConstTensor input, Tensor output) noexcept;

// Stacks the inputs' channels in order: out[..., c0 + j] = inputs[i][..., j]. Every input has
// the output's n, h and w; the output's c is the sum of theirs.
[[nodiscard]] LayerPlan plan_concat_channels(std::span<const Shape> inputs) noexcept;
[[nodiscard]] Status concat_channels(std::span<const ConstTensor> inputs, Tensor output) noexcept;

}  // namespace mixsup::nn
