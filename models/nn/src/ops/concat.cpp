#include "mixsup/nn/layers.hpp"

#include "ops.hpp"

namespace mixsup::nn::ops {

namespace {

LayerPlan plan(const Node& /*node*/, std::span<const Shape> inputs, std::ptrdiff_t /*pillars*/,
               std::ptrdiff_t /*batch*/) noexcept {
  return plan_concat_channels(inputs);
}

Status forward(const OpForward& a) noexcept {
  return concat_channels(a.inputs, a.output);
}

}  // namespace

const OpDef kConcat{OpKind::concat, "concat", plan, forward, nullptr};

}  // namespace mixsup::nn::ops
