#pragma once
// The runtime executor of a Graph's frozen form: batch norm folded into the layer before it
// (the layer's bias is the folded shift) and the activation fused into the kernel's epilogue.
//
// Start-up (allocates, throws std::invalid_argument for a bad capacity): construct from the
// Graph and a capacity; the plan lays every node's output into one activation buffer with
// lifetime-based reuse, and gives the scratch and total floats. Bind the weights (e.g. tensors
// of a memory-mapped weights file: the spans must outlive the FrozenGraph). Then run() per
// frame on the caller's workspace: no allocation, no exception, errors as Status.

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/nn/graph.hpp"
#include "mixsup/nn/status.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn {

struct GraphCapacity {
  std::ptrdiff_t points = 0;   // max rows of a point-row input
  std::ptrdiff_t pillars = 0;  // max pillars (0 when the graph has no pillar layers)
  std::ptrdiff_t batch = 1;    // max canvases of a scatter_to_bev node
  // Max shape of each input node in declaration order; empty: every input is a point-row
  // matrix {points, 1, 1, channels}. A frame's inputs may be smaller in any dimension.
  std::vector<Shape> input_shapes;
};

// One node's output in the activation buffer. Inputs live in the caller's memory (floats 0).
struct BufferPlan {
  std::string name;
  Shape shape;                     // at capacity
  std::size_t floats = 0;          // slot size, rounded up to 64 bytes
  std::size_t offset = 0;          // floats from the start of the activation buffer
  int first = 0;                   // the node that writes it
  int last = 0;                    // the last node that reads it (node count for outputs)
  std::size_t scratch_floats = 0;  // the node's forward scratch at capacity
};

struct GraphPlan {
  std::vector<BufferPlan> buffers;  // one per node, in node order
  std::size_t activation_floats = 0;
  std::size_t scratch_floats = 0;   // the max over nodes: they run one after another
  std::size_t unshared_floats = 0;  // every slot side by side: what reuse saves against

  // Workspace of run(): activations, then scratch (both multiples of 64 bytes).
  [[nodiscard]] std::size_t total_floats() const noexcept {
    return activation_floats + scratch_floats;
  }
  // One line per node "name floats offset", then the totals (for --print-plan).
  [[nodiscard]] std::string to_string() const;
};

// Plans `graph` at `capacity`. Greedy interval allocation in node order: a buffer is free once
// its last reader has run, outputs are never freed, and each new buffer takes the lowest
// offset where it fits between the live ones.
[[nodiscard]] GraphPlan plan_graph(const Graph& graph, const GraphCapacity& capacity);

struct NamedTensor {
  std::string_view name;
  std::span<const float> data;
};

class FrozenGraph {
 public:
  FrozenGraph(Graph graph, GraphCapacity capacity);

  [[nodiscard]] const Graph& graph() const noexcept { return graph_; }
  [[nodiscard]] const GraphPlan& plan() const noexcept { return plan_; }
  [[nodiscard]] const GraphCapacity& capacity() const noexcept { return capacity_; }

  // Binds every tensor of graph().frozen_params() (more may be given). On failure nothing is
  // bound and *problem (when given) names the tensor and the fault. Start-up only.
  Status bind(std::span<const NamedTensor> tensors, std::string* problem = nullptr);
  // The same through a lookup (an empty span: absent).
  Status bind(const std::function<std::span<const float>(std::string_view)>& lookup,
              std::string* problem = nullptr);
  [[nodiscard]] bool bound() const noexcept { return bound_; }

  // One frame (one run at a time per FrozenGraph: it keeps the frame's shapes and views);
  // inputs within the capacity; workspace of plan().total_floats() floats, 64-byte
  // aligned. Errors: invalid_argument before bind, buffer_too_small for a workspace below the
  // plan or a frame over the capacity, plus what the layers report. Never allocates.
  [[nodiscard]] Status run(const GraphInputs& inputs, std::span<float> workspace) noexcept;

  // Views of the output nodes (graph().outputs() order) after a successful run; they point into
  // the workspace of that run.
  [[nodiscard]] std::span<const ConstTensor> outputs() const noexcept { return outputs_; }
  // The node whose run failed last (-1: none or before the first node).
  [[nodiscard]] int failed_node() const noexcept { return failed_node_; }

 private:
  Graph graph_;
  GraphCapacity capacity_;
  GraphPlan plan_;
  std::vector<int> output_ids_;
  std::vector<std::span<const float>> weight_;  // per node
  std::vector<std::span<const float>> bias_;    // per node
  bool bound_ = false;
  // Per-frame state sized at construction, so run() only writes into it.
  std::vector<Shape> input_shapes_;
  std::vector<LayerPlan> frame_;
  std::vector<ConstTensor> views_;
  std::vector<ConstTensor> outputs_;
  int failed_node_ = -1;
};

}  // namespace mixsup::nn
