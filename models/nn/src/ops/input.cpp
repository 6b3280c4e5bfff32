// A tensor the caller provides: the plan checks it, the executors take it as it is.

#include "ops.hpp"

namespace mixsup::nn::ops {

namespace {

LayerPlan plan(const Node& node, std::span<const Shape> inputs, std::ptrdiff_t /*pillars*/,
               std::ptrdiff_t /*batch*/) noexcept {
  LayerPlan p;
  p.output = inputs[0];
  if (!p.output.valid()) {
    p.status = Status::invalid_argument;
  } else if (p.output.c != node.channels) {
    p.status = Status::shape_mismatch;
  }
  return p;
}

}  // namespace

const OpDef kInput{OpKind::input, "input", plan, nullptr, nullptr};

}  // namespace mixsup::nn::ops
