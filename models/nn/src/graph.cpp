#include "mixsup/nn/graph.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <utility>

#include "mixsup/nn/op.hpp"

namespace mixsup::nn {

namespace {

std::int64_t dim(std::ptrdiff_t v) {
  return static_cast<std::int64_t>(v);
}

[[noreturn]] void fail(const std::string& node, const std::string& why) {
  throw std::invalid_argument("graph node '" + node + "': " + why);
}

void check_channels(const std::string& name, std::ptrdiff_t channels) {
  if (channels <= 0) {
    fail(name, "channels must be > 0, got " + std::to_string(channels));
  }
}

void check_options(const std::string& name, const LayerOptions& o) {
  if (o.batch_norm && !(o.bn_epsilon > 0.0F)) {
    fail(name, "batch-norm epsilon must be > 0");
  }
  if (o.batch_norm && !(o.bn_momentum > 0.0F && o.bn_momentum <= 1.0F)) {
    fail(name, "batch-norm momentum must be in (0, 1]");
  }
}

}  // namespace

const Node& Graph::at(int id, const char* what) const {
  if (id < 0 || static_cast<std::size_t>(id) >= nodes_.size()) {
    throw std::invalid_argument(std::string("graph: unknown ") + what + " node id " +
                                std::to_string(id) + " (" + std::to_string(nodes_.size()) +
                                " nodes)");
  }
  return nodes_[static_cast<std::size_t>(id)];
}

int Graph::add(Node node) {
  if (node.name.empty()) {
    throw std::invalid_argument("graph: empty node name");
  }
  if (find(node.name) >= 0) {
    fail(node.name, "duplicate name");
  }
  for (const int in : node.inputs) {
    static_cast<void>(at(in, "input"));
  }
  nodes_.push_back(std::move(node));
  return static_cast<int>(nodes_.size()) - 1;
}

int Graph::input(std::string name, std::ptrdiff_t channels) {
  check_channels(name, channels);
  Node n;
  n.name = std::move(name);
  n.op = OpKind::input;
  n.channels = channels;
  return add(std::move(n));
}

int Graph::linear(std::string name, int in, std::ptrdiff_t out_channels, LayerOptions options) {
  static_cast<void>(at(in, "input"));
  check_channels(name, out_channels);
  check_options(name, options);
  Node n;
  n.name = std::move(name);
  n.op = OpKind::linear;
  n.inputs = {in};
  n.channels = out_channels;
  n.options = options;
  return add(std::move(n));
}

int Graph::conv2d(std::string name, int in, std::ptrdiff_t out_channels, int kernel, int stride,
                  LayerOptions options) {
  static_cast<void>(at(in, "input"));
  check_channels(name, out_channels);
  check_options(name, options);
  if (kernel < 1 || kernel > 7) {
    fail(name, "kernel must be in 1..7, got " + std::to_string(kernel));
  }
  if (stride < 1 || stride > 4) {
    fail(name, "stride must be in 1..4, got " + std::to_string(stride));
  }
  Node n;
  n.name = std::move(name);
  n.op = OpKind::conv2d;
  n.inputs = {in};
  n.channels = out_channels;
  n.conv.kernel = kernel;
  n.conv.stride = stride;
  n.conv.pad = kernel / 2;
  n.conv.activation = Activation::none;
  n.options = options;
  return add(std::move(n));
}

int Graph::conv_transpose2d(std::string name, int in, std::ptrdiff_t out_channels, int stride,
                            LayerOptions options) {
  static_cast<void>(at(in, "input"));
  check_channels(name, out_channels);
  check_options(name, options);
  if (stride < 1 || stride > 8) {
    fail(name, "stride must be in 1..8, got " + std::to_string(stride));
  }
  Node n;
  n.name = std::move(name);
  n.op = OpKind::conv_transpose2d;
  n.inputs = {in};
  n.channels = out_channels;
  n.deconv.stride = stride;
  n.deconv.activation = Activation::none;
  n.options = options;
  return add(std::move(n));
}

int Graph::relu(std::string name, int in) {
  const std::ptrdiff_t c = at(in, "input").channels;
  Node n;
  n.name = std::move(name);
  n.op = OpKind::relu;
  n.inputs = {in};
  n.channels = c;
  return add(std::move(n));
}

int Graph::sigmoid(std::string name, int in) {
  const std::ptrdiff_t c = at(in, "input").channels;
  Node n;
  n.name = std::move(name);
  n.op = OpKind::sigmoid;
  n.inputs = {in};
  n.channels = c;
  return add(std::move(n));
}

int Graph::concat(std::string name, std::vector<int> ins) {
  if (ins.empty() || ins.size() > kMaxOpInputs) {
    fail(name, "concat takes 1 to 16 inputs, got " + std::to_string(ins.size()));
  }
  std::ptrdiff_t c = 0;
  for (const int in : ins) {
    c += at(in, "input").channels;
  }
  Node n;
  n.name = std::move(name);
  n.op = OpKind::concat;
  n.inputs = std::move(ins);
  n.channels = c;
  return add(std::move(n));
}

int Graph::pillar_max(std::string name, int in) {
  const std::ptrdiff_t c = at(in, "input").channels;
  for (const Node& node : nodes_) {
    if (node.op == OpKind::pillar_max) {
      fail(name, "a graph has at most one pillar_max (GraphInputs holds one pillar index)");
    }
  }
  Node n;
  n.name = std::move(name);
  n.op = OpKind::pillar_max;
  n.inputs = {in};
  n.channels = c;
  return add(std::move(n));
}

int Graph::scatter_to_bev(std::string name, int in, std::ptrdiff_t canvas_h,
                          std::ptrdiff_t canvas_w) {
  const std::ptrdiff_t c = at(in, "input").channels;
  if (canvas_h <= 0 || canvas_w <= 0) {
    fail(name, "canvas must be at least 1 x 1, got " + std::to_string(canvas_h) + " x " +
                   std::to_string(canvas_w));
  }
  Node n;
  n.name = std::move(name);
  n.op = OpKind::scatter_to_bev;
  n.inputs = {in};
  n.channels = c;
  n.canvas_h = canvas_h;
  n.canvas_w = canvas_w;
  const int id = add(std::move(n));
  if (canvas_h_ == 0) {
    canvas_h_ = canvas_h;
    canvas_w_ = canvas_w;
  }
  return id;
}

void Graph::mark_output(int node) {
  static_cast<void>(at(node, "output"));
  Node& n = nodes_[static_cast<std::size_t>(node)];
  if (n.op == OpKind::input) {
    fail(n.name, "an input cannot be an output");
  }
  n.is_output = true;
}

std::vector<int> Graph::outputs() const {
  std::vector<int> ids;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].is_output) {
      ids.push_back(static_cast<int>(i));
    }
  }
  return ids;
}

std::vector<int> Graph::input_ids() const {
  std::vector<int> ids;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].op == OpKind::input) {
      ids.push_back(static_cast<int>(i));
    }
  }
  return ids;
}

std::vector<int> Graph::last_reader() const {
  std::vector<int> last(nodes_.size(), -1);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    for (const int in : nodes_[i].inputs) {
      last[static_cast<std::size_t>(in)] = static_cast<int>(i);
    }
  }
  return last;
}

int Graph::find(std::string_view name) const noexcept {
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

bool Node::has_weights() const noexcept {
  return op_def(op).weight_shape != nullptr;
}

std::vector<ParamSpec> Graph::training_params() const {
  std::vector<ParamSpec> specs;
  for (const Node& n : nodes_) {
    if (!n.has_weights()) {
      continue;
    }
    const std::ptrdiff_t in_c = nodes_[static_cast<std::size_t>(n.inputs[0])].channels;
    specs.push_back({n.name + ".weight", op_def(n.op).weight_shape(n, in_c)});
    if (n.options.bias) {
      specs.push_back({n.name + ".bias", {dim(n.channels)}});
    }
    if (n.options.batch_norm) {
      for (const char* part : {".bn.gamma", ".bn.beta", ".bn.mean", ".bn.var"}) {
        specs.push_back({n.name + part, {dim(n.channels)}});
      }
    }
  }
  return specs;
}

std::vector<ParamSpec> Graph::frozen_params() const {
  std::vector<ParamSpec> specs;
  for (const Node& n : nodes_) {
    if (!n.has_weights()) {
      continue;
    }
    const std::ptrdiff_t in_c = nodes_[static_cast<std::size_t>(n.inputs[0])].channels;
    specs.push_back({n.name + ".weight", op_def(n.op).weight_shape(n, in_c)});
    if (n.frozen_bias()) {
      specs.push_back({n.name + ".bias", {dim(n.channels)}});
    }
  }
  return specs;
}

Status Graph::plan(std::span<const Shape> input_shapes, std::ptrdiff_t pillars,
                   std::ptrdiff_t batch, std::span<LayerPlan> out,
                   int* failed_node) const noexcept {
  if (out.size() != nodes_.size()) {
    return Status::shape_mismatch;
  }
  std::size_t next_input = 0;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& n = nodes_[i];
    std::array<Shape, kMaxOpInputs> shapes{};
    std::span<const Shape> in(shapes.data(), n.inputs.size());
    for (std::size_t k = 0; k < n.inputs.size(); ++k) {
      shapes[k] = out[static_cast<std::size_t>(n.inputs[k])].output;
    }
    LayerPlan p;
    if (n.op == OpKind::input) {
      // An input's "input" is the caller's next shape.
      if (next_input >= input_shapes.size()) {
        p.status = Status::shape_mismatch;
      } else {
        in = input_shapes.subspan(next_input++, 1);
      }
    }
    if (p.status == Status::ok) {
      p = op_def(n.op).plan(n, in, pillars, batch);
    }
    out[i] = p;
    if (p.status != Status::ok) {
      if (failed_node != nullptr) {
        *failed_node = static_cast<int>(i);
      }
      return p.status;
    }
  }
  if (next_input != input_shapes.size()) {
    if (failed_node != nullptr) {
      *failed_node = -1;
    }
    return Status::shape_mismatch;
  }
  return Status::ok;
}

}  // namespace mixsup::nn
