// Set-up (parameters by name, initialisation) and the data-parallel step; the executor, the
// backward pass and the optimiser have files of their own.

#include "mixsup/train/graph_trainer.hpp"

#include <algorithm>
#include <exception>
#include <numeric>
#include <string>
#include <thread>
#include <utility>

#include "mixsup/train/dist/gradient_exchange.hpp"
#include "mixsup/train/init.hpp"

#include "ops/train_ops.hpp"
#include "replica.hpp"

namespace mixsup::train {

namespace {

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
  ops::check_train_op_registry();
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
  local_count_ = config_.replicas;
  if (config_.exchange != nullptr && config_.exchange->size() > 1) {
    exchange_ = config_.exchange;
    const dist::ReplicaRange mine =
        dist::local_replicas(config_.replicas, exchange_->rank(), exchange_->size());
    first_local_ = mine.first;
    local_count_ = mine.count;
    for (int r = 0; r < config_.replicas; ++r) {
      Replica& rep = *replicas_[static_cast<std::size_t>(r)];
      rep.remote = r < mine.first || r >= mine.first + mine.count;
      if (rep.remote) {
        rep.remote_rows.assign(nodes.size(), 0.0);
      }
    }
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
    const std::size_t fan_in = ops::train_op_def(n.op).fan_in(n, in_c);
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

double GraphTrainer::step(std::span<const nn::GraphInputs> batch, const ReplicaLoss& loss) {
  const int count_r = local_count_;
  if (static_cast<int>(batch.size()) != count_r) {
    throw TrainError("graph trainer: " + std::to_string(batch.size()) + " replica inputs for " +
                     std::to_string(count_r) + " replicas");
  }
  std::vector<double> losses(replicas_.size(), 0.0);
  const auto work = [&](int local) {
    const int r = first_local_ + local;
    Replica& rep = replica(r);
    zero_replica_gradients(r);
    run_forward(rep, batch[static_cast<std::size_t>(local)], true);
    rep.out_grad.resize(rep.outputs.size());
    std::vector<nn::Tensor> grads;
    for (std::size_t k = 0; k < rep.outputs.size(); ++k) {
      const nn::Tensor g = detail::view(rep.out_grad[k], rep.outputs[k].shape());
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
  if (exchange_ != nullptr) {
    share_replicas(losses);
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
