// The trainer's backward pass: reverse node order through the backward half of each op
// (ops/), summing the contributions of a node read by several nodes.

#include "mixsup/train/backward.hpp"

#include <algorithm>
#include <array>
#include <span>
#include <string>
#include <utility>

#include "mixsup/nn/op.hpp"
#include "mixsup/train/graph_trainer.hpp"

#include "ops/train_ops.hpp"
#include "replica.hpp"

namespace mixsup::train {

using detail::view;
using nn::OpKind;

namespace {

// Hands an op the targets of its node's inputs through the trainer's target / commit.
template <typename Target, typename Commit>
class NodeSink final : public ops::GradSink {
 public:
  NodeSink(const nn::Node& node, const std::vector<nn::LayerPlan>& plans,
           std::vector<nn::AlignedBuffer>& own, const Target& target, const Commit& commit)
      : node_(node), plans_(plans), own_(own), target_(target), commit_(commit) {}
  nn::Tensor target(std::size_t input) override { return target_(node_.inputs[input]); }
  void commit(std::size_t input) override { commit_(node_.inputs[input]); }
  nn::Tensor part(std::size_t input) override {
    own_.resize(node_.inputs.size());
    const auto id = static_cast<std::size_t>(node_.inputs[input]);
    return view(own_[input], plans_[id].output);
  }

 private:
  const nn::Node& node_;
  const std::vector<nn::LayerPlan>& plans_;
  std::vector<nn::AlignedBuffer>& own_;
  const Target& target_;
  const Commit& commit_;
};

}  // namespace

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
    std::array<nn::ConstTensor, nn::kMaxOpInputs> parts{};
    for (std::size_t k = 0; k < n.inputs.size(); ++k) {
      parts[k] = r.views[static_cast<std::size_t>(n.inputs[k])];
    }
    const nn::ConstTensor y = r.views[i];
    const LayerIndex& li = layer_[i];
    if (n.has_weights()) {
      // The training form's activation and batch norm, in reverse, before the op's own part.
      if (n.options.activation == nn::Activation::relu) {
        relu_backward(y, g, g);
      }
      if (li.gamma >= 0) {
        const auto c = static_cast<std::size_t>(n.channels);
        batch_norm_backward(view(r.pre[i], shape), value(li.gamma), r.mean[i].span().first(c),
                            r.var[i].span().first(c), n.options.bn_epsilon, g, g, grad_of(li.gamma),
                            grad_of(li.beta));
      }
    }
    NodeSink sink(n, r.plans, r.input_parts[i], target, commit);
    ops::train_op_def(n.op).backward(
        {n, std::span<const nn::ConstTensor>(parts.data(), n.inputs.size()), y, g, value(li.weight),
         grad_of(li.weight), grad_of(li.bias), r.argmax[i], r.inputs.coords, sink});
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

}  // namespace mixsup::train
