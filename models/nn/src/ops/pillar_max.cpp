#include "mixsup/nn/pillars.hpp"

#include "ops.hpp"

namespace mixsup::nn::ops {

namespace {

LayerPlan plan(const Node& /*node*/, std::span<const Shape> inputs, std::ptrdiff_t pillars,
               std::ptrdiff_t /*batch*/) noexcept {
  return plan_pillar_max(inputs[0], pillars);
}

Status forward(const OpForward& a) noexcept {
  return pillar_max(a.inputs[0], a.graph.pillar_of_point, a.output, a.argmax);
}

}  // namespace

const OpDef kPillarMax{OpKind::pillar_max, "pillar_max", plan, forward, nullptr};

}  // namespace mixsup::nn::ops
