#pragma once
// The detector training loop: seeded epochs over the training data, batches prepared on 2
// threads, MixSup assignment and losses, GraphTrainer steps (2 replicas), a progress line,
// periodic checkpoints that resume exactly, and the frozen weights at the end.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "mixsup/detectors/config.hpp"
#include "mixsup/train/assign/anchor_loss.hpp"
#include "mixsup/train/assign/assign.hpp"
#include "mixsup/train/assign/augment.hpp"
#include "mixsup/train/assign/loss.hpp"
#include "mixsup/train/assign/proposal_assign.hpp"
#include "mixsup/train/loop/training_data.hpp"

namespace mixsup::train {

namespace dist {
class GradientExchange;
}

// CenterPoint's losses with two changes, each measured on mixsup's benchmark (see
// offline/train/README.md): the box loss weighs 1, not 0.25, and the yaw loss forgives a
// reversed heading (heading_weight 0.3), which about halves the yaw error.
inline CenterLossConfig default_training_loss() {
  CenterLossConfig c;
  c.regression_weight = 1.0;
  c.regression.heading_weight = 0.3;
  return c;
}

struct TrainOptions {
  detectors::Config model{};
  AugmentConfig augment{};
  bool augmentation = true;
  std::array<std::int32_t, 3> min_radius = {3, 2, 2};  // cluster / floor radius per class
  CenterLossConfig loss = default_training_loss();     // centerpoint-pillar
  AnchorLossConfig anchor_loss{};                      // anchor-pillar: SECOND's
  int epochs = 20;
  // Two-stage models (model.refine.enabled): after the first stage's epochs, the second stage
  // trains for these on the frozen first stage (docs/method.md section 4).
  struct RefineTraining {
    int epochs = 4;
    ProposalAssignConfig proposals{};
    AnchorLossConfig box_loss{};     // beta and code weights of the residual loss
    double regression_weight = 1.0;  // PV-RCNN's RoI head: score and box losses weigh 1 each
  } refine{};
  int batch_size = 4;  // samples per step, split evenly over the replicas
  int replicas = 2;
  int threads = 2;
  double max_lr = 3e-3;
  double weight_decay = 0.01;
  double max_grad_norm = 35.0;
  std::uint64_t seed = 1;
  std::filesystem::path out_dir;                 // checkpoint.bin, weights.mixsupw, train_log.tsv
  int checkpoint_every = 200;                    // steps; also at the end of every epoch
  int log_every = 10;                            // steps between progress lines
  std::optional<std::int64_t> stop_after_steps;  // stop early (tests; a resumed run goes on)
  // Several processes (mpirun; not owned, not part of the fingerprint): this one prepares and
  // runs its share of each batch's replicas, and only rank 0 writes the log, the checkpoints and
  // the weights. The numbers are those of one process with the same replicas, bit for bit.
  dist::GradientExchange* exchange = nullptr;
};

struct StepReport {
  int epoch = 0;
  std::int64_t step = 0;
  std::int64_t total_steps = 0;
  double loss = 0.0;
  double heatmap = 0.0;     // anchor-pillar: the classification loss
  double regression = 0.0;  // anchor-pillar: the box (residual) loss
  double lr = 0.0;
  double samples_per_s = 0.0;  // over the last StepRate::kWindow progress intervals
  double eta_s = 0.0;          // at that rate
  // 2: a two-stage model's second stage (heatmap: its score loss, regression: its box loss;
  // step and total_steps go on from the first stage's).
  int stage = 1;
};

using StepCallback = std::function<void(const StepReport&)>;

struct TrainResult {
  std::int64_t steps = 0;
  bool finished = false;  // false when stop_after_steps cut the run
  bool resumed = false;
  double last_loss = 0.0;
  std::filesystem::path weights;     // written when finished
  std::filesystem::path checkpoint;  // the last one written
};

// Resumes from out_dir/checkpoint.bin when it exists and belongs to the same options
// (otherwise refuses with TrainError rather than mixing two runs). With an exchange every rank
// calls it with the same options and data, and every rank reads the same checkpoint (a shared
// folder); options or a resume step that differ between ranks throw TrainError on every rank.
// on_step is called on every rank.
TrainResult train_detector(const TrainOptions& options, const TrainingData& data,
                           const StepCallback& on_step = {});

// The options as JSON (stored in checkpoints to refuse resuming a different run) and the
// mixsup train config file format.
[[nodiscard]] std::string options_fingerprint(const TrainOptions& options);

}  // namespace mixsup::train
