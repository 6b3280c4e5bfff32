#include "mixsup/nn/layers.hpp"

#include "ops.hpp"

namespace mixsup::nn::ops {

namespace {

LayerPlan plan(const Node& node, std::span<const Shape> inputs, std::ptrdiff_t /*pillars*/,
               std::ptrdiff_t /*batch*/) noexcept {
  return plan_linear(inputs[0], node.channels);
}

Status forward(const OpForward& a) noexcept {
  return linear(a.inputs[0], a.weights, a.output, a.scratch, a.activation);
}

std::vector<std::int64_t> weight_shape(const Node& node, std::ptrdiff_t in_channels) {
  return {in_channels, node.channels};
}

}  // namespace

const OpDef kLinear{OpKind::linear, "linear", plan, forward, weight_shape};

}  // namespace mixsup::nn::ops
