#include "mixsup/nn/pillars.hpp"

#include "ops.hpp"

namespace mixsup::nn::ops {

namespace {

LayerPlan plan(const Node& node, std::span<const Shape> inputs, std::ptrdiff_t /*pillars*/,
               std::ptrdiff_t batch) noexcept {
  return plan_scatter_to_bev(inputs[0], batch, node.canvas_h, node.canvas_w);
}

Status forward(const OpForward& a) noexcept {
  const ConstTensor in = a.inputs[0];
  const auto pillars = static_cast<std::size_t>(in.rows());
  if (a.graph.coords.size() < pillars) {
    return Status::shape_mismatch;
  }
  return scatter_to_bev(in, a.graph.coords.first(pillars), a.output);
}

}  // namespace

const OpDef kScatterToBev{OpKind::scatter_to_bev, "scatter_to_bev", plan, forward, nullptr};

}  // namespace mixsup::nn::ops
