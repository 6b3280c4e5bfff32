#pragma once
// Backward of every layer of models/nn. Each takes what its forward saw (input, output or the
// saved statistics / argmax) and the gradient of the loss with respect to the forward's output.
//
// Conventions:
// - Input gradients (grad_in) are overwritten. An empty grad_in view (no data) skips that
//   computation, e.g. for the first layer of a network.
// - Parameter gradients (grad_weight, grad_bias, grad_gamma, grad_beta) are ACCUMULATED (+=),
//   so a trainer zeroes them once per step and layers shared across a batch split add up.
//   An empty span skips that parameter.
// - Shapes are checked against the forward's plan; a mismatch throws TrainError.
// - Backward is offline code: it allocates its scratch (im2col patches) itself.
// - Fused activations are not differentiated: the trainer runs forward with Activation::none
//   and applies ReLU as its own layer, so a params.activation other than none throws.

#include <cstdint>
#include <span>

#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/layers.hpp"
#include "mixsup/nn/pillars.hpp"
#include "mixsup/nn/tensor.hpp"
#include "mixsup/train/error.hpp"

namespace mixsup::train {

// out = in W + b: grad_in = grad_out W^T, grad_weight += in^T grad_out (W is [in_c][out_c]),
// grad_bias += column sums of grad_out.
void linear_backward(nn::ConstTensor input, std::span<const float> weight, nn::ConstTensor grad_out,
                     nn::Tensor grad_in, std::span<float> grad_weight, std::span<float> grad_bias);

// From the forward's OUTPUT (ReLU's mask is out > 0; sigmoid's derivative is y (1 - y)).
// grad_in may alias grad_out.
void relu_backward(nn::ConstTensor output, nn::ConstTensor grad_out, nn::Tensor grad_in);
void sigmoid_backward(nn::ConstTensor output, nn::ConstTensor grad_out, nn::Tensor grad_in);

// Training-form batch norm from the statistics batch_norm_train returned (mean, biased var):
// with xh = (x - mean) / sqrt(var + eps) and m rows,
//   grad_beta += sum g, grad_gamma += sum g xh,
//   grad_in = gamma / sqrt(var + eps) * (g - grad_beta_batch / m - xh grad_gamma_batch / m).
// Sums are taken in double.
void batch_norm_backward(nn::ConstTensor input, std::span<const float> gamma,
                         std::span<const float> mean, std::span<const float> var, float epsilon,
                         nn::ConstTensor grad_out, nn::Tensor grad_in, std::span<float> grad_gamma,
                         std::span<float> grad_beta);

// Routes each (pillar, channel) gradient to the point that won the max (the argmax the forward
// wrote, -1 for empty pillars). Points that won nothing get 0. grad_in: [points, c].
void pillar_max_backward(std::span<const std::int32_t> argmax, nn::ConstTensor grad_out,
                         nn::Tensor grad_in);

// Gathers each pillar's row back from the canvas gradient. When two pillars share a cell the
// forward kept the later one, so only that one receives the gradient.
void scatter_to_bev_backward(std::span<const nn::BevCoord> coords, nn::ConstTensor grad_canvas,
                             nn::Tensor grad_pillars);

// Convolution with the forward's params (any kernel, stride, padding of conv2d).
// weight HWIO [k][k][in_c][out_c]; grad_weight has the same layout; grad_bias [out_c].
void conv2d_backward(const nn::Conv2dParams& params, nn::ConstTensor input,
                     std::span<const float> weight, nn::ConstTensor grad_out, nn::Tensor grad_in,
                     std::span<float> grad_weight, std::span<float> grad_bias);

// Transposed convolution (kernel == stride); weight [in_c][k][k][out_c].
void conv_transpose2d_backward(const nn::ConvTranspose2dParams& params, nn::ConstTensor input,
                               std::span<const float> weight, nn::ConstTensor grad_out,
                               nn::Tensor grad_in, std::span<float> grad_weight,
                               std::span<float> grad_bias);

// Splits the output gradient back into the inputs' channel ranges, in order: every entry of
// grad_inputs is a view with its input's shape, and their channels sum to grad_out's.
void concat_channels_backward(nn::ConstTensor grad_out, std::span<const nn::Tensor> grad_inputs);

}  // namespace mixsup::train
