// Element-wise ops: the output has the input's shape.

#include "mixsup/nn/layers.hpp"

#include "ops.hpp"

namespace mixsup::nn::ops {

namespace {

LayerPlan same_shape(const Node& /*node*/, std::span<const Shape> inputs,
                     std::ptrdiff_t /*pillars*/, std::ptrdiff_t /*batch*/) noexcept {
  LayerPlan p;
  p.output = inputs[0];
  return p;
}

Status relu_forward(const OpForward& a) noexcept {
  return relu(a.inputs[0], a.output);
}

Status sigmoid_forward(const OpForward& a) noexcept {
  return sigmoid(a.inputs[0], a.output);
}

}  // namespace

const OpDef kRelu{OpKind::relu, "relu", same_shape, relu_forward, nullptr};
const OpDef kSigmoid{OpKind::sigmoid, "sigmoid", same_shape, sigmoid_forward, nullptr};

}  // namespace mixsup::nn::ops
