#include "mixsup/nn/conv.hpp"

#include "ops.hpp"

namespace mixsup::nn::ops {

namespace {

LayerPlan plan(const Node& node, std::span<const Shape> inputs, std::ptrdiff_t /*pillars*/,
               std::ptrdiff_t /*batch*/) noexcept {
  return plan_conv_transpose2d(node.deconv, inputs[0], node.channels);
}

Status forward(const OpForward& a) noexcept {
  ConvTranspose2dParams p = a.node.deconv;
  p.activation = a.activation;
  return conv_transpose2d(p, a.inputs[0], a.weights, a.output, a.scratch);
}

std::vector<std::int64_t> weight_shape(const Node& node, std::ptrdiff_t in_channels) {
  return {in_channels, node.deconv.stride, node.deconv.stride, node.channels};
}

}  // namespace

const OpDef kConvTranspose2d{OpKind::conv_transpose2d, "conv_transpose2d", plan, forward,
                             weight_shape};

}  // namespace mixsup::nn::ops
