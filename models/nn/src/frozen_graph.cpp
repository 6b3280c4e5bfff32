#include "mixsup/nn/frozen_graph.hpp"

#include <algorithm>
#include <array>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "mixsup/nn/op.hpp"

namespace mixsup::nn {

namespace {

struct Live {
  std::size_t offset;
  std::size_t floats;
  int last;
};

std::size_t lowest_fit(std::vector<Live>& live, std::size_t floats) {
  std::sort(live.begin(), live.end(),
            [](const Live& a, const Live& b) { return a.offset < b.offset; });
  std::size_t candidate = 0;
  for (const Live& l : live) {
    if (candidate + floats <= l.offset) {
      break;
    }
    candidate = std::max(candidate, l.offset + l.floats);
  }
  return candidate;
}

std::size_t product(const std::vector<std::int64_t>& shape) {
  return std::accumulate(
      shape.begin(), shape.end(), std::size_t{1},
      [](std::size_t a, std::int64_t d) { return a * static_cast<std::size_t>(d); });
}

}  // namespace

std::string GraphPlan::to_string() const {
  std::string s;
  for (const BufferPlan& b : buffers) {
    s += b.name + " " + std::to_string(b.floats) + " " + std::to_string(b.offset) + "\n";
  }
  s += "activations " + std::to_string(activation_floats) + " floats (" +
       std::to_string(unshared_floats) + " without reuse), scratch " +
       std::to_string(scratch_floats) + " floats, total " + std::to_string(total_floats()) +
       " floats\n";
  return s;
}

GraphPlan plan_graph(const Graph& graph, const GraphCapacity& capacity) {
  check_op_registry();
  const std::vector<Node>& nodes = graph.nodes();
  const std::vector<int> inputs = graph.input_ids();
  std::vector<Shape> input_shapes = capacity.input_shapes;
  if (input_shapes.empty()) {
    if (capacity.points <= 0 && !inputs.empty()) {
      throw std::invalid_argument("graph capacity: points must be > 0 for point-row inputs");
    }
    for (const int id : inputs) {
      input_shapes.push_back(
          Shape::matrix(capacity.points, nodes[static_cast<std::size_t>(id)].channels));
    }
  } else if (input_shapes.size() != inputs.size()) {
    throw std::invalid_argument("graph capacity: " + std::to_string(input_shapes.size()) +
                                " input shapes for " + std::to_string(inputs.size()) +
                                " input nodes");
  }
  std::vector<LayerPlan> layers(nodes.size());
  int failed = -1;
  const Status status = graph.plan(input_shapes, capacity.pillars, capacity.batch, layers, &failed);
  if (status != Status::ok) {
    const std::string where =
        failed >= 0 ? "node '" + nodes[static_cast<std::size_t>(failed)].name + "'" : "inputs";
    throw std::invalid_argument("graph capacity: " + where + ": " + std::string(describe(status)));
  }

  const int count = static_cast<int>(nodes.size());
  std::vector<int> last = graph.last_reader();
  GraphPlan plan;
  plan.buffers.resize(nodes.size());
  std::vector<Live> live;
  for (int i = 0; i < count; ++i) {
    const auto u = static_cast<std::size_t>(i);
    BufferPlan& b = plan.buffers[u];
    b.name = nodes[u].name;
    b.shape = layers[u].output;
    b.first = i;
    b.last = nodes[u].is_output ? count : std::max(last[u], i);
    b.scratch_floats = aligned_floats(layers[u].scratch_floats);
    plan.scratch_floats = std::max(plan.scratch_floats, b.scratch_floats);
    if (nodes[u].op == OpKind::input) {
      continue;
    }
    // Free what no later node reads: its last reader ran before node i.
    std::erase_if(live, [i](const Live& l) { return l.last < i; });
    b.floats = aligned_floats(b.shape.size());
    b.offset = lowest_fit(live, b.floats);
    live.push_back({b.offset, b.floats, b.last});
    plan.activation_floats = std::max(plan.activation_floats, b.offset + b.floats);
    plan.unshared_floats += b.floats;
  }
  return plan;
}

FrozenGraph::FrozenGraph(Graph graph, GraphCapacity capacity)
    : graph_(std::move(graph)),
      capacity_(std::move(capacity)),
      plan_(plan_graph(graph_, capacity_)) {
  const std::size_t n = graph_.nodes().size();
  output_ids_ = graph_.outputs();
  weight_.resize(n);
  bias_.resize(n);
  input_shapes_.resize(graph_.input_ids().size());
  frame_.resize(n);
  views_.resize(n);
  outputs_.resize(output_ids_.size());
}

Status FrozenGraph::bind(const std::function<std::span<const float>(std::string_view)>& lookup,
                         std::string* problem) {
  const std::vector<Node>& nodes = graph_.nodes();
  std::vector<std::span<const float>> weight(nodes.size());
  std::vector<std::span<const float>> bias(nodes.size());
  const auto take = [&](const std::string& name, std::size_t floats, std::span<const float>& into) {
    const std::span<const float> data = lookup(name);
    if (data.empty()) {
      if (problem != nullptr) {
        *problem = "tensor '" + name + "' missing";
      }
      return Status::invalid_argument;
    }
    if (data.size() != floats) {
      if (problem != nullptr) {
        *problem = "tensor '" + name + "' has " + std::to_string(data.size()) +
                   " floats, the graph needs " + std::to_string(floats);
      }
      return Status::shape_mismatch;
    }
    into = data;
    return Status::ok;
  };
  for (const ParamSpec& spec : graph_.frozen_params()) {
    const std::size_t dot = spec.name.rfind('.');
    const int id = graph_.find(std::string_view(spec.name).substr(0, dot));
    const bool is_bias = spec.name.compare(dot, std::string::npos, ".bias") == 0;
    const auto u = static_cast<std::size_t>(id);
    const Status s = take(spec.name, product(spec.shape), is_bias ? bias[u] : weight[u]);
    if (s != Status::ok) {
      return s;
    }
  }
  weight_ = std::move(weight);
  bias_ = std::move(bias);
  bound_ = true;
  return Status::ok;
}

Status FrozenGraph::bind(std::span<const NamedTensor> tensors, std::string* problem) {
  return bind(
      [tensors](std::string_view name) -> std::span<const float> {
        for (const NamedTensor& t : tensors) {
          if (t.name == name) {
            return t.data;
          }
        }
        return {};
      },
      problem);
}

Status FrozenGraph::run(const GraphInputs& inputs, std::span<float> workspace) noexcept {
  failed_node_ = -1;
  if (!bound_) {
    return Status::invalid_argument;
  }
  if (workspace.size() < plan_.total_floats()) {
    return Status::buffer_too_small;
  }
  if (!workspace.empty() && !is_aligned(workspace.data())) {
    return Status::misaligned;
  }
  if (inputs.tensors.size() != input_shapes_.size()) {
    return Status::shape_mismatch;
  }
  for (std::size_t k = 0; k < input_shapes_.size(); ++k) {
    input_shapes_[k] = inputs.tensors[k].shape();
  }
  Status status = graph_.plan(input_shapes_, inputs.pillars, inputs.batch, frame_, &failed_node_);
  if (status != Status::ok) {
    return status;
  }
  const std::span<float> scratch = workspace.subspan(plan_.activation_floats, plan_.scratch_floats);
  const std::vector<Node>& nodes = graph_.nodes();
  std::size_t next_input = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    failed_node_ = static_cast<int>(i);
    const Node& n = nodes[i];
    const BufferPlan& b = plan_.buffers[i];
    if (n.op == OpKind::input) {
      views_[i] = inputs.tensors[next_input++];
      continue;
    }
    Tensor out;
    status = make_view(workspace.subspan(b.offset, b.floats), frame_[i].output, out);
    if (status != Status::ok) {
      return status;  // a frame above the capacity: its output does not fit the slot
    }
    std::array<ConstTensor, kMaxOpInputs> parts{};
    for (std::size_t k = 0; k < n.inputs.size(); ++k) {
      parts[k] = views_[static_cast<std::size_t>(n.inputs[k])];
    }
    const OpForward args{n,
                         std::span<const ConstTensor>(parts.data(), n.inputs.size()),
                         ConvWeights{weight_[i], bias_[i]},
                         n.options.activation,
                         inputs,
                         out,
                         scratch,
                         {}};
    status = op_def(n.op).forward(args);
    if (status != Status::ok) {
      return status;
    }
    views_[i] = out;
  }
  for (std::size_t k = 0; k < output_ids_.size(); ++k) {
    outputs_[k] = views_[static_cast<std::size_t>(output_ids_[k])];
  }
  failed_node_ = -1;
  return Status::ok;
}

}  // namespace mixsup::nn
