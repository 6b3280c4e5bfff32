// The trainer's optimiser side: the replica gradient sum, the running statistics, clipping and
// the Adam step on the schedule.

#include <algorithm>
#include <span>
#include <vector>

#include "mixsup/train/graph_trainer.hpp"

#include "replica.hpp"

namespace mixsup::train {

double GraphTrainer::learning_rate(std::int64_t step) const noexcept {
  if (config_.schedule.total_steps == 0) {
    return config_.schedule.max_lr;
  }
  return OneCycle(config_.schedule).lr(step);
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
      const double rows =
          rep->remote ? rep->remote_rows[i] : static_cast<double>(rep->plans[i].output.rows());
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

}  // namespace mixsup::train
