#pragma once
// Trains an nn::Graph: owns its parameters, gradients and batch-norm running statistics (by
// name, in graph.training_params() order), runs the training form (layer without bias when a
// batch norm follows -> batch_norm_train -> ReLU) keeping what backward needs, runs backward
// from the gradients of the output nodes, and steps Adam / AdamW on a one-cycle schedule.
//
// Data parallel: a batch comes split into config.replicas parts. Each replica has its own
// activations, batch-norm statistics and parameter gradients; after all replicas ran, their
// gradients are summed in replica order into the shared gradient. Replicas are spread over
// config.threads threads, and because nothing a replica computes depends on the thread that
// computes it, the numbers depend on the replica count only, never on the thread count.
//
// Several processes (config.exchange, e.g. mpirun): each runs its share of the replicas
// (dist::local_replicas) and gets the others' gradients, batch statistics and losses through
// the exchange, then every process sums all R replicas in replica order, so the numbers are
// those of one process with R replicas, bit for bit (mixsup/train/dist/gradient_exchange.hpp).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/nn/graph.hpp"
#include "mixsup/nn/tensor.hpp"
#include "mixsup/train/error.hpp"
#include "mixsup/train/optim.hpp"

namespace mixsup::train {

namespace dist {
class GradientExchange;
}

struct GraphTrainerConfig {
  int replicas = 2;        // parts of every batch; the numbers depend on this
  int threads = 2;         // threads running the replicas; the numbers do not depend on this
  std::uint64_t seed = 1;  // Kaiming initialisation, one stream per layer
  AdamConfig adam{};
  // total_steps == 0: a constant learning rate of max_lr; otherwise one-cycle over total_steps.
  OneCycleConfig schedule{};
  double max_grad_norm = 0.0;  // global gradient-norm clipping; 0: none
  // Not owned, must outlive the trainer; null or a size of 1: every replica runs here.
  // Otherwise `replicas` counts the replicas of all processes and this one runs its own.
  dist::GradientExchange* exchange = nullptr;
};

// One tensor of graph.training_params().
struct GraphParam {
  std::string name;
  std::vector<std::int64_t> shape;
  std::vector<float> value;
  std::vector<float> grad;  // the shared (reduced) gradient; empty for running statistics
  bool trainable = true;    // false for "<node>.bn.mean" / "<node>.bn.var"
  bool decay = true;        // weight decay: weights only, not biases or batch-norm gamma/beta
};

// The loss of one replica. Fills `grads` (one per output node, shaped like the outputs and
// zeroed) with d loss / d output and returns the replica's loss; the step's loss is the sum over
// replicas, so normalise by the whole batch. Called concurrently for different replicas, with
// the replica's index among all processes' replicas (config.exchange).
using ReplicaLoss = std::function<double(int replica, std::span<const nn::ConstTensor> outputs,
                                         std::span<const nn::Tensor> grads)>;

class GraphTrainer {
 public:
  // Throws TrainError for a graph without outputs or a config out of range.
  GraphTrainer(nn::Graph graph, GraphTrainerConfig config);
  ~GraphTrainer();
  GraphTrainer(const GraphTrainer&) = delete;
  GraphTrainer& operator=(const GraphTrainer&) = delete;

  [[nodiscard]] const nn::Graph& graph() const noexcept { return graph_; }
  [[nodiscard]] const GraphTrainerConfig& config() const noexcept { return config_; }
  [[nodiscard]] std::span<const GraphParam> params() const noexcept { return params_; }
  // The parameter of that name; throws TrainError if the graph has none.
  [[nodiscard]] GraphParam& param(std::string_view name);
  [[nodiscard]] const GraphParam& param(std::string_view name) const;

  // Kaiming normal weights (each layer its own stream from `seed` and the layer's index),
  // biases at their node's options.bias_init, gamma 1, beta 0, running mean 0 and var 1. The
  // constructor calls it with config.seed.
  void initialize(std::uint64_t seed);

  // One optimiser step on a batch given as one GraphInputs per replica (their memory must stay
  // valid during the call): zero gradients, forward / loss / backward of every replica, sum
  // of the replica gradients, running-statistics update, clipping, Adam at the schedule's
  // learning rate. Returns the loss (sum over replicas, in replica order). With an exchange,
  // `replicas` holds this process's replicas (local_replicas()) and every process must call it.
  double step(std::span<const nn::GraphInputs> replicas, const ReplicaLoss& loss);

  // The parts of step(), for custom loops and tests. forward_train keeps every activation
  // backward needs (the GraphInputs' memory must stay valid until backward); backward
  // ACCUMULATES into the replica's parameter gradients; reduce_gradients overwrites the shared
  // gradients with the replica sum; apply_step clips, updates running statistics from the
  // replicas' last batch statistics and steps the optimiser.
  void zero_replica_gradients(int replica);
  void forward_train(int replica, const nn::GraphInputs& inputs);
  [[nodiscard]] std::span<const nn::ConstTensor> outputs(int replica) const;
  void backward(int replica, std::span<const nn::ConstTensor> output_grads);
  void reduce_gradients();
  void apply_step();
  // A replica's own gradient of parameter `name` (trainable only).
  [[nodiscard]] std::span<const float> replica_gradient(int replica, std::string_view name) const;
  // The replicas this process runs: [first, first + count) of config.replicas.
  [[nodiscard]] int first_local_replica() const noexcept { return first_local_; }
  [[nodiscard]] int local_replicas() const noexcept { return local_count_; }

  // Eval form (batch norm with the running statistics), no state change. The views stay valid
  // until the next forward_eval.
  [[nodiscard]] std::span<const nn::ConstTensor> forward_eval(const nn::GraphInputs& inputs);

  [[nodiscard]] std::int64_t steps_done() const noexcept { return steps_; }
  [[nodiscard]] double learning_rate(std::int64_t step) const noexcept;
  [[nodiscard]] double last_grad_norm() const noexcept { return last_grad_norm_; }
  [[nodiscard]] const Adam& optimizer() const noexcept { return *adam_; }

  // Everything needed to resume exactly: parameters, running statistics, Adam moments and
  // step, the schedule position, and the caller's `extra_json` (data-loader RNG state, epoch
  // ...; must be JSON). Written through a temporary file and a rename. Throws CheckpointError.
  void save_checkpoint(const std::filesystem::path& path, std::string_view extra_json = "{}") const;
  // Loads a checkpoint of the same graph (names and shapes must match) and returns its extra
  // JSON. Refuses a wrong magic, version, truncated or corrupt (CRC) file with the file and
  // the reason. On failure the trainer is left as it was.
  std::string load_checkpoint(const std::filesystem::path& path);

 private:
  struct Replica;
  struct LayerIndex {
    int weight = -1, bias = -1, gamma = -1, beta = -1, mean = -1, var = -1;
  };
  void run_forward(Replica& r, const nn::GraphInputs& inputs, bool training);
  [[nodiscard]] Replica& replica(int r) const;
  [[nodiscard]] std::span<const float> value(int index) const;
  // With an exchange: the other processes' replica gradients, batch statistics and losses
  // into their replica slots (replica_exchange.cpp).
  void share_replicas(std::span<double> losses);

  nn::Graph graph_;
  GraphTrainerConfig config_;
  std::vector<GraphParam> params_;
  std::vector<LayerIndex> layer_;  // per node
  std::vector<int> trainable_;     // param indices Adam sees, in order
  std::vector<std::unique_ptr<Replica>> replicas_;
  std::unique_ptr<Replica> eval_;
  std::unique_ptr<Adam> adam_;
  std::int64_t steps_ = 0;
  double last_grad_norm_ = 0.0;
  dist::GradientExchange* exchange_ = nullptr;  // null: alone
  std::vector<std::byte> sent_;      // this rank's replica blocks, kept: a step reuses the pages
  std::vector<std::byte> received_;  // every rank's
  int first_local_ = 0;
  int local_count_ = 0;
};

class CheckpointError : public TrainError {
 public:
  using TrainError::TrainError;
};

}  // namespace mixsup::train
