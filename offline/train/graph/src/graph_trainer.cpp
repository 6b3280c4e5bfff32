#include "mixsup/train/graph_trainer.hpp"

#include <algorithm>
#include <array>
#include <exception>
#include <numeric>
#include <string>
#include <thread>
#include <utility>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/layers.hpp"
#include "mixsup/nn/pillars.hpp"
#include "mixsup/train/backward.hpp"
#include "mixsup/train/init.hpp"

namespace mixsup::train {

namespace {

using nn::AlignedBuffer;
using nn::OpKind;

void ensure(AlignedBuffer& b, std::size_t floats) {
  if (b.size() < floats) {
    b = AlignedBuffer(floats);
  }
}

nn::Tensor view(AlignedBuffer& b, nn::Shape shape) {
  ensure(b, shape.size());
  nn::Tensor t;
  if (nn::make_view(b.span(), shape, t) != nn::Status::ok) {
    throw TrainError("graph trainer: cannot view a buffer of " + std::to_string(b.size()) +
                     " floats");
  }
  return t;
}

void check(nn::Status s, const nn::Node& node, const char* what) {
  if (s != nn::Status::ok) {
    throw TrainError("graph node '" + node.name + "' " + what + ": " +
                     std::string(nn::describe(s)));
  }
}

std::size_t count(const std::vector<std::int64_t>& shape) {
  return std::accumulate(
      shape.begin(), shape.end(), std::size_t{1},
      [](std::size_t a, std::int64_t d) { return a * static_cast<std::size_t>(d); });
}

// A layer's own stream: splitmix64 of the seed and the node index, so adding a layer does not
// change the others' initial weights.
std::uint64_t layer_seed(std::uint64_t seed, std::size_t node) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(node) + 1);
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

}  // namespace

struct GraphTrainer::Replica {
  std::vector<AlignedBuffer> pre;   // per layer with batch norm: the layer's output (BN input)
  std::vector<AlignedBuffer> out;   // per node: its output (inputs: unused)
  std::vector<AlignedBuffer> grad;  // per node: d loss / d output
  std::vector<AlignedBuffer> tmp;   // per node: a contribution to be added into grad
  std::vector<char> grad_written;
  std::vector<AlignedBuffer> mean;  // per batch-norm layer: the batch statistics
  std::vector<AlignedBuffer> var;
  std::vector<std::vector<std::int32_t>> argmax;         // per pillar_max
  std::vector<std::vector<AlignedBuffer>> concat_parts;  // per concat: its inputs' gradients
  std::vector<nn::LayerPlan> plans;
  std::vector<nn::Shape> input_shapes;
  std::vector<nn::ConstTensor> views;
  std::vector<nn::ConstTensor> outputs;
  std::vector<AlignedBuffer> out_grad;  // step(): the loss's gradients, one per output
  AlignedBuffer scratch;
  std::vector<std::vector<float>> param_grad;  // per param (empty for running statistics)
  nn::GraphInputs inputs;
  bool has_forward = false;

  explicit Replica(std::size_t nodes)
      : pre(nodes),
        out(nodes),
        grad(nodes),
        tmp(nodes),
        grad_written(nodes, 0),
        mean(nodes),
        var(nodes),
        argmax(nodes),
        concat_parts(nodes),
        plans(nodes),
        views(nodes) {}
};

GraphTrainer::GraphTrainer(nn::Graph graph, GraphTrainerConfig config)
    : graph_(std::move(graph)), config_(config) {
  if (config_.replicas < 1 || config_.threads < 1) {
    throw TrainError("graph trainer: replicas and threads must be >= 1, got " +
                     std::to_string(config_.replicas) + " and " + std::to_string(config_.threads));
  }
  if (graph_.outputs().empty()) {
    throw TrainError("graph trainer: the graph has no output node");
  }
  if (!(config_.max_grad_norm >= 0.0)) {
    throw TrainError("graph trainer: max_grad_norm must be >= 0");
  }
  if (config_.schedule.total_steps != 0) {
    static_cast<void>(OneCycle(config_.schedule));  // validates
  } else if (!(config_.schedule.max_lr >= 0.0)) {
    throw TrainError("graph trainer: max_lr must be >= 0");
  }
  const std::vector<nn::Node>& nodes = graph_.nodes();
  layer_.resize(nodes.size());
  for (const nn::ParamSpec& spec : graph_.training_params()) {
    GraphParam p;
    p.name = spec.name;
    p.shape = spec.shape;
    p.value.assign(count(spec.shape), 0.0F);
    // Node names may hold dots ("head.heatmap"): the suffix is ".bn.<x>" or the last ".<x>".
    std::size_t dot = spec.name.rfind('.');
    if (dot >= 3 && spec.name.compare(dot - 3, 4, ".bn.") == 0) {
      dot -= 3;
    }
    const std::string suffix = spec.name.substr(dot);
    const int found = graph_.find(spec.name.substr(0, dot));
    if (found < 0) {
      throw TrainError("graph trainer: parameter '" + spec.name + "' names no node");
    }
    const auto node = static_cast<std::size_t>(found);
    LayerIndex& li = layer_[node];
    const int index = static_cast<int>(params_.size());
    if (suffix == ".weight") {
      li.weight = index;
    } else if (suffix == ".bias") {
      li.bias = index;
      p.decay = false;
    } else if (suffix == ".bn.gamma") {
      li.gamma = index;
      p.decay = false;
    } else if (suffix == ".bn.beta") {
      li.beta = index;
      p.decay = false;
    } else if (suffix == ".bn.mean") {
      li.mean = index;
      p.trainable = false;
    } else {
      li.var = index;
      p.trainable = false;
    }
    if (p.trainable) {
      p.grad.assign(p.value.size(), 0.0F);
      trainable_.push_back(index);
    } else {
      p.decay = false;
    }
    params_.push_back(std::move(p));
  }
  std::vector<ParamRef> refs;
  for (const int i : trainable_) {
    GraphParam& p = params_[static_cast<std::size_t>(i)];
    refs.push_back({p.value, p.grad, p.decay});
  }
  adam_ = std::make_unique<Adam>(std::move(refs), config_.adam);
  for (int r = 0; r < config_.replicas; ++r) {
    auto rep = std::make_unique<Replica>(nodes.size());
    rep->param_grad.resize(params_.size());
    for (const int i : trainable_) {
      rep->param_grad[static_cast<std::size_t>(i)].assign(
          params_[static_cast<std::size_t>(i)].value.size(), 0.0F);
    }
    replicas_.push_back(std::move(rep));
  }
  eval_ = std::make_unique<Replica>(nodes.size());
  initialize(config_.seed);
}

GraphTrainer::~GraphTrainer() = default;

GraphParam& GraphTrainer::param(std::string_view name) {
  for (GraphParam& p : params_) {
    if (p.name == name) {
      return p;
    }
  }
  throw TrainError("graph trainer: no parameter '" + std::string(name) + "'");
}

const GraphParam& GraphTrainer::param(std::string_view name) const {
  return const_cast<GraphTrainer*>(this)->param(
      name);  // NOLINT(cppcoreguidelines-pro-type-const-cast)
}

GraphTrainer::Replica& GraphTrainer::replica(int r) const {
  if (r < 0 || r >= static_cast<int>(replicas_.size())) {
    throw TrainError("graph trainer: replica " + std::to_string(r) + " of " +
                     std::to_string(replicas_.size()));
  }
  return *replicas_[static_cast<std::size_t>(r)];
}

std::span<const float> GraphTrainer::value(int index) const {
  if (index < 0) {
    return {};
  }
  return params_[static_cast<std::size_t>(index)].value;
}

void GraphTrainer::initialize(std::uint64_t seed) {
  const std::vector<nn::Node>& nodes = graph_.nodes();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const nn::Node& n = nodes[i];
    const LayerIndex& li = layer_[i];
    if (li.weight < 0) {
      continue;
    }
    const auto in_c =
        static_cast<std::size_t>(nodes[static_cast<std::size_t>(n.inputs[0])].channels);
    std::size_t fan_in = 0;
    switch (n.op) {
      case OpKind::linear:
        fan_in = fan_in_linear(in_c);
        break;
      case OpKind::conv2d:
        fan_in = fan_in_conv2d(static_cast<std::size_t>(n.conv.kernel), in_c);
        break;
      default:
        fan_in = fan_in_conv_transpose2d(in_c);
        break;
    }
    auto& p = params_;
    kaiming_normal(p[static_cast<std::size_t>(li.weight)].value, fan_in, layer_seed(seed, i));
    if (li.bias >= 0) {
      constant_init(p[static_cast<std::size_t>(li.bias)].value, n.options.bias_init);
    }
    if (li.gamma >= 0) {
      constant_init(p[static_cast<std::size_t>(li.gamma)].value, 1.0F);
      constant_init(p[static_cast<std::size_t>(li.beta)].value, 0.0F);
      constant_init(p[static_cast<std::size_t>(li.mean)].value, 0.0F);
      constant_init(p[static_cast<std::size_t>(li.var)].value, 1.0F);
    }
  }
}

double GraphTrainer::learning_rate(std::int64_t step) const noexcept {
  if (config_.schedule.total_steps == 0) {
    return config_.schedule.max_lr;
  }
  return OneCycle(config_.schedule).lr(step);
}

void GraphTrainer::run_forward(Replica& r, const nn::GraphInputs& inputs, bool training) {
  const std::vector<nn::Node>& nodes = graph_.nodes();
  r.input_shapes.resize(inputs.tensors.size());
  for (std::size_t k = 0; k < inputs.tensors.size(); ++k) {
    r.input_shapes[k] = inputs.tensors[k].shape();
  }
  int failed = -1;
  const nn::Status planned =
      graph_.plan(r.input_shapes, inputs.pillars, inputs.batch, r.plans, &failed);
  if (planned != nn::Status::ok) {
    throw TrainError("graph trainer: " +
                     (failed >= 0 ? "node '" + nodes[static_cast<std::size_t>(failed)].name + "'"
                                  : std::string("inputs")) +
                     ": " + std::string(nn::describe(planned)));
  }
  std::size_t scratch = 0;
  for (const nn::LayerPlan& p : r.plans) {
    scratch = std::max(scratch, p.scratch_floats);
  }
  ensure(r.scratch, std::max<std::size_t>(scratch, 1));
  const std::span<float> sc = r.scratch.span();
  r.inputs = inputs;
  std::size_t next_input = 0;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const nn::Node& n = nodes[i];
    const nn::Shape shape = r.plans[i].output;
    if (n.op == OpKind::input) {
      r.views[i] = inputs.tensors[next_input++];
      continue;
    }
    const nn::ConstTensor in = r.views[static_cast<std::size_t>(n.inputs[0])];
    const nn::Tensor out = view(r.out[i], shape);
    nn::Status s = nn::Status::ok;
    if (n.has_weights()) {
      const LayerIndex& li = layer_[i];
      const bool bn = li.gamma >= 0;
      const nn::Tensor z = bn ? view(r.pre[i], shape) : out;
      const nn::ConvWeights w{value(li.weight), value(li.bias)};
      if (n.op == OpKind::linear) {
        s = nn::linear(in, w, z, sc);
      } else if (n.op == OpKind::conv2d) {
        s = nn::conv2d(n.conv, in, w, z, sc);
      } else {
        s = nn::conv_transpose2d(n.deconv, in, w, z, sc);
      }
      check(s, n, "forward");
      if (bn) {
        const auto c = static_cast<std::size_t>(n.channels);
        ensure(r.mean[i], c);
        ensure(r.var[i], c);
        if (training) {
          s = nn::batch_norm_train(z, value(li.gamma), value(li.beta), n.options.bn_epsilon, out,
                                   {r.mean[i].span().first(c), r.var[i].span().first(c)});
        } else {
          s = nn::fold_batch_norm(value(li.gamma), value(li.beta), value(li.mean), value(li.var),
                                  n.options.bn_epsilon, r.mean[i].span().first(c),
                                  r.var[i].span().first(c));
          check(s, n, "batch-norm folding");
          s = nn::batch_norm_inference(z, r.mean[i].span().first(c), r.var[i].span().first(c), out);
        }
        check(s, n, "batch norm");
      }
      if (n.options.activation == nn::Activation::relu) {
        s = nn::relu(out, out);
      }
    } else {
      switch (n.op) {
        case OpKind::relu:
          s = nn::relu(in, out);
          break;
        case OpKind::sigmoid:
          s = nn::sigmoid(in, out);
          break;
        case OpKind::concat: {
          std::vector<nn::ConstTensor> parts;
          for (const int k : n.inputs) {
            parts.push_back(r.views[static_cast<std::size_t>(k)]);
          }
          s = nn::concat_channels(parts, out);
          break;
        }
        case OpKind::pillar_max:
          r.argmax[i].resize(shape.size());
          s = nn::pillar_max(in, inputs.pillar_of_point, out, r.argmax[i]);
          break;
        case OpKind::scatter_to_bev: {
          const auto pillars = static_cast<std::size_t>(in.rows());
          if (inputs.coords.size() < pillars) {
            throw TrainError("graph node '" + n.name +
                             "': " + std::to_string(inputs.coords.size()) + " coords for " +
                             std::to_string(pillars) + " pillars");
          }
          s = nn::scatter_to_bev(in, inputs.coords.first(pillars), out);
          break;
        }
        default:
          break;
      }
    }
    check(s, n, "forward");
    r.views[i] = out;
  }
  r.outputs.clear();
  for (const int id : graph_.outputs()) {
    r.outputs.push_back(r.views[static_cast<std::size_t>(id)]);
  }
  r.has_forward = true;
}

void GraphTrainer::forward_train(int replica_index, const nn::GraphInputs& inputs) {
  run_forward(replica(replica_index), inputs, true);
}

std::span<const nn::ConstTensor> GraphTrainer::outputs(int replica_index) const {
  return replica(replica_index).outputs;
}

std::span<const nn::ConstTensor> GraphTrainer::forward_eval(const nn::GraphInputs& inputs) {
  run_forward(*eval_, inputs, false);
  return eval_->outputs;
}

void GraphTrainer::zero_replica_gradients(int replica_index) {
  for (std::vector<float>& g : replica(replica_index).param_grad) {
    std::fill(g.begin(), g.end(), 0.0F);
  }
}

void GraphTrainer::backward(int replica_index, std::span<const nn::ConstTensor> output_grads) {
  Replica& r = replica(replica_index);
  if (!r.has_forward) {
    throw TrainError("graph trainer: backward of replica " + std::to_string(replica_index) +
                     " before its forward");
  }
  const std::vector<nn::Node>& nodes = graph_.nodes();
  const std::vector<int> outs = graph_.outputs();
  if (output_grads.size() != outs.size()) {
    throw TrainError("graph trainer: " + std::to_string(output_grads.size()) +
                     " output gradients for " + std::to_string(outs.size()) + " outputs");
  }
  std::fill(r.grad_written.begin(), r.grad_written.end(), 0);

  // Where the gradient for node `id` goes: straight into its gradient the first time, else
  // into tmp and then added (a node read by several later nodes sums their contributions).
  // Input nodes get no gradient.
  const auto target = [&](int id) -> nn::Tensor {
    const auto u = static_cast<std::size_t>(id);
    if (nodes[u].op == OpKind::input) {
      return {};
    }
    return view(r.grad_written[u] != 0 ? r.tmp[u] : r.grad[u], r.plans[u].output);
  };
  const auto commit = [&](int id) {
    const auto u = static_cast<std::size_t>(id);
    if (nodes[u].op == OpKind::input) {
      return;
    }
    if (r.grad_written[u] != 0) {
      const std::size_t n = r.plans[u].output.size();
      float* g = r.grad[u].data();
      const float* t = r.tmp[u].data();
      for (std::size_t k = 0; k < n; ++k) {
        g[k] += t[k];
      }
    }
    r.grad_written[u] = 1;
  };

  for (std::size_t k = 0; k < outs.size(); ++k) {
    const auto u = static_cast<std::size_t>(outs[k]);
    if (output_grads[k].shape() != r.plans[u].output) {
      throw TrainError("graph trainer: gradient of output '" + nodes[u].name +
                       "' has the wrong shape");
    }
    const nn::Tensor t = target(outs[k]);
    std::copy_n(output_grads[k].data(), t.size(), t.data());
    commit(outs[k]);
  }

  const auto grad_of = [&](int index) -> std::span<float> {
    if (index < 0) {
      return {};
    }
    return r.param_grad[static_cast<std::size_t>(index)];
  };

  for (std::size_t i = nodes.size(); i-- > 0;) {
    const nn::Node& n = nodes[i];
    if (n.op == OpKind::input || r.grad_written[i] == 0) {
      continue;
    }
    const nn::Shape shape = r.plans[i].output;
    const nn::Tensor g = view(r.grad[i], shape);
    const int in_id = n.inputs[0];
    const nn::ConstTensor in = r.views[static_cast<std::size_t>(in_id)];
    const nn::ConstTensor y = r.views[i];
    if (n.has_weights()) {
      const LayerIndex& li = layer_[i];
      if (n.options.activation == nn::Activation::relu) {
        relu_backward(y, g, g);
      }
      if (li.gamma >= 0) {
        const auto c = static_cast<std::size_t>(n.channels);
        batch_norm_backward(view(r.pre[i], shape), value(li.gamma), r.mean[i].span().first(c),
                            r.var[i].span().first(c), n.options.bn_epsilon, g, g, grad_of(li.gamma),
                            grad_of(li.beta));
      }
      const nn::Tensor gin = target(in_id);
      if (n.op == OpKind::linear) {
        linear_backward(in, value(li.weight), g, gin, grad_of(li.weight), grad_of(li.bias));
      } else if (n.op == OpKind::conv2d) {
        conv2d_backward(n.conv, in, value(li.weight), g, gin, grad_of(li.weight), grad_of(li.bias));
      } else {
        conv_transpose2d_backward(n.deconv, in, value(li.weight), g, gin, grad_of(li.weight),
                                  grad_of(li.bias));
      }
      commit(in_id);
      continue;
    }
    switch (n.op) {
      case OpKind::relu:
        relu_backward(y, g, target(in_id));
        commit(in_id);
        break;
      case OpKind::sigmoid:
        sigmoid_backward(y, g, target(in_id));
        commit(in_id);
        break;
      case OpKind::concat: {
        // Split into buffers of their own first: an input listed twice gets two parts.
        std::vector<AlignedBuffer>& own = r.concat_parts[i];
        own.resize(n.inputs.size());
        std::vector<nn::Tensor> parts;
        for (std::size_t k = 0; k < n.inputs.size(); ++k) {
          parts.push_back(view(own[k], r.plans[static_cast<std::size_t>(n.inputs[k])].output));
        }
        concat_channels_backward(g, parts);
        for (std::size_t k = 0; k < n.inputs.size(); ++k) {
          const nn::Tensor t = target(n.inputs[k]);
          if (t.data() != nullptr) {
            std::copy_n(parts[k].data(), t.size(), t.data());
            commit(n.inputs[k]);
          }
        }
        break;
      }
      case OpKind::pillar_max:
        pillar_max_backward(r.argmax[i], g, target(in_id));
        commit(in_id);
        break;
      case OpKind::scatter_to_bev:
        scatter_to_bev_backward(r.inputs.coords.first(static_cast<std::size_t>(in.rows())), g,
                                target(in_id));
        commit(in_id);
        break;
      default:
        break;
    }
  }
}

std::span<const float> GraphTrainer::replica_gradient(int replica_index,
                                                      std::string_view name) const {
  const Replica& r = replica(replica_index);
  for (std::size_t i = 0; i < params_.size(); ++i) {
    if (params_[i].name == name) {
      return r.param_grad[i];
    }
  }
  throw TrainError("graph trainer: no parameter '" + std::string(name) + "'");
}

void GraphTrainer::reduce_gradients() {
  // Fixed order: replica 0, then 1, ... whatever thread computed them.
  for (const int i : trainable_) {
    const auto u = static_cast<std::size_t>(i);
    std::vector<float>& g = params_[u].grad;
    std::copy(replicas_[0]->param_grad[u].begin(), replicas_[0]->param_grad[u].end(), g.begin());
    for (std::size_t r = 1; r < replicas_.size(); ++r) {
      const std::vector<float>& rg = replicas_[r]->param_grad[u];
      for (std::size_t k = 0; k < g.size(); ++k) {
        g[k] += rg[k];
      }
    }
  }
}

void GraphTrainer::apply_step() {
  // Running statistics from the replicas' batch statistics, averaged in replica order; the
  // variance with each replica's rows / (rows - 1) correction, as PyTorch keeps it.
  const std::vector<nn::Node>& nodes = graph_.nodes();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const LayerIndex& li = layer_[i];
    if (li.gamma < 0) {
      continue;
    }
    std::vector<float>& rm = params_[static_cast<std::size_t>(li.mean)].value;
    std::vector<float>& rv = params_[static_cast<std::size_t>(li.var)].value;
    const double m = nodes[i].options.bn_momentum;
    int used = 0;
    std::vector<double> mean(rm.size(), 0.0);
    std::vector<double> var(rm.size(), 0.0);
    for (const auto& rep : replicas_) {
      if (!rep->has_forward) {
        continue;
      }
      const auto rows = static_cast<double>(rep->plans[i].output.rows());
      const double correction = rows > 1.0 ? rows / (rows - 1.0) : 1.0;
      for (std::size_t c = 0; c < rm.size(); ++c) {
        mean[c] += rep->mean[i][c];
        var[c] += static_cast<double>(rep->var[i][c]) * correction;
      }
      ++used;
    }
    if (used == 0) {
      continue;
    }
    for (std::size_t c = 0; c < rm.size(); ++c) {
      rm[c] = static_cast<float>((1.0 - m) * rm[c] + m * mean[c] / used);
      rv[c] = static_cast<float>((1.0 - m) * rv[c] + m * var[c] / used);
    }
  }
  std::vector<std::span<float>> grads;
  std::vector<std::span<const float>> cgrads;
  for (const int i : trainable_) {
    grads.emplace_back(params_[static_cast<std::size_t>(i)].grad);
    cgrads.emplace_back(params_[static_cast<std::size_t>(i)].grad);
  }
  if (config_.max_grad_norm > 0.0) {
    last_grad_norm_ = clip_grad_norm(grads, config_.max_grad_norm);
  } else {
    last_grad_norm_ = global_grad_norm(cgrads);
  }
  adam_->step(learning_rate(steps_));
  ++steps_;
}

double GraphTrainer::step(std::span<const nn::GraphInputs> batch, const ReplicaLoss& loss) {
  const int count_r = static_cast<int>(replicas_.size());
  if (static_cast<int>(batch.size()) != count_r) {
    throw TrainError("graph trainer: " + std::to_string(batch.size()) + " replica inputs for " +
                     std::to_string(count_r) + " replicas");
  }
  std::vector<double> losses(replicas_.size(), 0.0);
  const auto work = [&](int r) {
    Replica& rep = replica(r);
    zero_replica_gradients(r);
    run_forward(rep, batch[static_cast<std::size_t>(r)], true);
    rep.out_grad.resize(rep.outputs.size());
    std::vector<nn::Tensor> grads;
    for (std::size_t k = 0; k < rep.outputs.size(); ++k) {
      const nn::Tensor g = view(rep.out_grad[k], rep.outputs[k].shape());
      std::fill_n(g.data(), g.size(), 0.0F);
      grads.push_back(g);
    }
    losses[static_cast<std::size_t>(r)] = loss(r, rep.outputs, grads);
    std::vector<nn::ConstTensor> cgrads(grads.begin(), grads.end());
    backward(r, cgrads);
  };
  const int threads = std::min(config_.threads, count_r);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  const auto worker = [&](int t) {
    try {
      for (int r = t; r < count_r; r += threads) {
        work(r);
      }
    } catch (...) {
      errors[static_cast<std::size_t>(t)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) {
    pool.emplace_back(worker, t);
  }
  worker(0);
  for (std::thread& th : pool) {
    th.join();
  }
  for (const std::exception_ptr& e : errors) {
    if (e) {
      std::rethrow_exception(e);
    }
  }
  reduce_gradients();
  apply_step();
  double total = 0.0;
  for (const double l : losses) {
    total += l;
  }
  return total;
}

}  // namespace mixsup::train
