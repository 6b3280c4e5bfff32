#include "mixsup/nn/conv.hpp"

#include "ops.hpp"

namespace mixsup::nn::ops {

namespace {

LayerPlan plan(const Node& node, std::span<const Shape> inputs, std::ptrdiff_t /*pillars*/,
               std::ptrdiff_t /*batch*/) noexcept {
  return plan_conv2d(node.conv, inputs[0], node.channels);
}

Status forward(const OpForward& a) noexcept {
  Conv2dParams p = a.node.conv;
  p.activation = a.activation;
  return conv2d(p, a.inputs[0], a.weights, a.output, a.scratch);
}

std::vector<std::int64_t> weight_shape(const Node& node, std::ptrdiff_t in_channels) {
  return {node.conv.kernel, node.conv.kernel, in_channels, node.channels};
}

}  // namespace

const OpDef kConv2d{OpKind::conv2d, "conv2d", plan, forward, weight_shape};

}  // namespace mixsup::nn::ops
