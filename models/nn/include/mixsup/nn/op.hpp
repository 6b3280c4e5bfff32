#pragma once
// The forward half of every op, registered once per OpKind (in the manner of TFLite Micro's
// kernel registrations): shape inference, the forward and the parameter shapes. Graph::plan,
// the parameter lists, FrozenGraph::run and the trainer's executor all dispatch through this
// table, so an op is defined in one file (src/ops/) and nothing else switches on OpKind. The
// backward half lives in offline/train (graph/src/ops/), indexed by the same OpKind, because
// models/ must not know about training.
//
// Plain function pointers, no std::function: the runtime calls plan and forward every frame,
// where nothing may allocate, lock or throw.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/nn/plan.hpp"
#include "mixsup/nn/status.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn {

inline constexpr std::size_t kMaxOpInputs = 16;  // what concat_channels takes
// OpKind's values run 0 .. scatter_to_bev without gaps; a new op goes last and moves this.
inline constexpr std::size_t kOpKindCount = static_cast<std::size_t>(OpKind::scatter_to_bev) + 1;

struct OpForward {
  const Node& node;
  std::span<const ConstTensor> inputs;  // the node's inputs, in order
  ConvWeights weights;                  // "<node>.weight" and "<node>.bias"; empty without
  // The runtime fuses the node's activation into the kernel; the trainer passes none and runs
  // batch norm and the activation itself, because they come between layer and activation.
  Activation activation;
  const GraphInputs& graph;  // pillar_of_point and coords
  Tensor output;
  std::span<float> scratch;
  std::span<std::int32_t> argmax;  // kept for backward (pillar_max); empty at runtime
};

struct OpDef {
  OpKind kind;
  const char* name;
  // Output shape and scratch from the input shapes; an input node gets the caller's shape.
  LayerPlan (*plan)(const Node& node, std::span<const Shape> inputs, std::ptrdiff_t pillars,
                    std::ptrdiff_t batch) noexcept;
  // nullptr for input nodes: their output is the caller's tensor.
  Status (*forward)(const OpForward& args) noexcept;
  // The shape of "<node>.weight" from the first input's channels; nullptr: no parameters.
  std::vector<std::int64_t> (*weight_shape)(const Node& node, std::ptrdiff_t in_channels);
};

// Indexing only: the table was checked at start-up (check_op_registry), so a hot path may call
// this per node.
[[nodiscard]] const OpDef& op_def(OpKind kind) noexcept;

// Throws std::logic_error when an OpKind has no entry, an entry sits at another kind's index or
// lacks its plan / forward. The executors call it at construction.
void check_op_registry();

}  // namespace mixsup::nn
