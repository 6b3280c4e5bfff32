// The trainer's executor: the training and eval forms of the graph through the forward half of
// each op (mixsup/nn/op.hpp), keeping what backward needs.

#include <algorithm>
#include <array>
#include <span>
#include <string>

#include "mixsup/nn/layers.hpp"
#include "mixsup/nn/op.hpp"
#include "mixsup/train/graph_trainer.hpp"

#include "ops/train_ops.hpp"
#include "replica.hpp"

namespace mixsup::train {

using detail::check;
using detail::ensure;
using detail::view;
using nn::OpKind;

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
    std::array<nn::ConstTensor, nn::kMaxOpInputs> parts{};
    for (std::size_t k = 0; k < n.inputs.size(); ++k) {
      parts[k] = r.views[static_cast<std::size_t>(n.inputs[k])];
    }
    const std::span<const nn::ConstTensor> in(parts.data(), n.inputs.size());
    const nn::OpDef& def = nn::op_def(n.op);
    const nn::Tensor out = view(r.out[i], shape);
    nn::Status s = nn::Status::ok;
    if (n.has_weights()) {
      // Training form: the layer alone, then batch norm and the activation here.
      const LayerIndex& li = layer_[i];
      const bool bn = li.gamma >= 0;
      const nn::Tensor z = bn ? view(r.pre[i], shape) : out;
      const nn::ConvWeights w{value(li.weight), value(li.bias)};
      s = def.forward({n, in, w, nn::Activation::none, inputs, z, sc, {}});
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
      std::span<std::int32_t> argmax;
      if (ops::train_op_def(n.op).keeps_argmax) {
        r.argmax[i].resize(shape.size());
        argmax = r.argmax[i];
      }
      s = def.forward({n, in, {}, nn::Activation::none, inputs, out, sc, argmax});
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
  Replica& r = replica(replica_index);
  if (r.remote) {
    throw TrainError("graph trainer: replica " + std::to_string(replica_index) +
                     " runs in another process");
  }
  run_forward(r, inputs, true);
}

std::span<const nn::ConstTensor> GraphTrainer::outputs(int replica_index) const {
  return replica(replica_index).outputs;
}

std::span<const nn::ConstTensor> GraphTrainer::forward_eval(const nn::GraphInputs& inputs) {
  run_forward(*eval_, inputs, false);
  return eval_->outputs;
}

}  // namespace mixsup::train
