// mixsup train: trains a pillar detector (one- or two-stage) on a data set and a label set with
// MixSup's assignment (box labels and cluster labels; all boxes is full supervision). Writes
// RUN/model_config.json, RUN/checkpoint.bin (periodically; a rerun of the same command
// resumes from it), RUN/train_log.tsv and, at the end, RUN/weights.mixsupw.
//
// Under mpirun (a build with MPI) every process is one rank: each runs its share of the batch's
// replicas, rank 0 alone prints and writes, and an error on any rank ends the whole job with
// that rank's message (offline/train/README.md, "Training on several machines").

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mixsup/labels/label_set_file.hpp"
#include "mixsup/model/config_json.hpp"
#include "mixsup/train/dist/world.hpp"
#include "mixsup/train/loop/train_loop.hpp"
#include "mixsup/train/loop/training_data.hpp"

#include "commands.hpp"
#include "model_config_file.hpp"
#include "progress.hpp"

namespace mixsup::cli {
namespace {

struct TrainArgs {
  std::string data;
  std::string labels;
  std::string out;
  std::string config;
  train::TrainOptions options;
  bool no_augment = false;
  bool no_copy_paste = false;
  std::int64_t stop_after = 0;
  bool direction = false;
  float mount_height = 0.0F;
  std::string architecture;
  bool translation_invariant = false;
  double rotation_deg = -1.0;  // < 0: the augmentation's default
};

std::string clock_text(double s) {
  char buf[32];
  const auto t = static_cast<long>(s + 0.5);
  std::snprintf(buf, sizeof buf, "%ldh%02ldm%02lds", t / 3600, t / 60 % 60, t % 60);
  return buf;
}

// Test only: "RANK:STEP" makes that rank throw after that step's progress report (tests/offline/
// cli/mpi_train.cmake checks that the job then ends with the rank's message, nobody hanging).
struct InjectedFailure {
  int rank = -1;
  long long step = -1;
};

InjectedFailure injected_failure() {
  InjectedFailure f;
  if (const char* v = std::getenv("MIXSUP_TEST_FAIL_AT_STEP"); v != nullptr) {
    if (std::sscanf(v, "%d:%lld", &f.rank, &f.step) != 2) {
      throw std::runtime_error("MIXSUP_TEST_FAIL_AT_STEP must be RANK:STEP, got '" +
                               std::string(v) + "'");
    }
  }
  return f;
}

void train_on(TrainArgs& a, train::dist::World& world) {
  train::TrainOptions& o = a.options;
  const bool lead = world.rank() == 0;
  o.exchange = world.size() > 1 ? &world.exchange() : nullptr;
  const InjectedFailure fail = injected_failure();
  if (!a.config.empty()) {
    o.model = read_model_config(a.config);
  }
  const bool two_stage = a.architecture == detectors::kCenterPointTwoStage ||
                         a.architecture == detectors::kAnchorTwoStage;
  if (a.architecture == detectors::kAnchorPillar || a.architecture == detectors::kAnchorTwoStage) {
    o.model.architecture = detectors::Architecture::anchor_pillar;
    o.model.backbone.direction_bins = 2;  // the anchor head always has its direction bins
  } else if (a.architecture == detectors::kCenterPointPillar ||
             a.architecture == detectors::kCenterPointTwoStage) {
    o.model.architecture = detectors::Architecture::centerpoint_pillar;
  }
  if (!a.architecture.empty()) {
    o.model.refine.enabled = two_stage;
  }
  if (a.direction) {
    o.model.backbone.direction_bins = 2;
  }
  if (a.mount_height > 0.0F) {
    o.model.sensor.mount_height = a.mount_height;
  }
  if (a.translation_invariant) {
    o.model.point_features.absolute_xy = false;
  }
  if (a.rotation_deg >= 0.0) {
    o.augment.global.max_rotation = a.rotation_deg * std::numbers::pi / 180.0;
  }
  o.out_dir = a.out;
  o.augmentation = !a.no_augment;
  o.augment.copy_paste = !a.no_copy_paste;
  if (a.stop_after > 0) {
    o.stop_after_steps = a.stop_after;
  }
  const labels::LabelSet set = labels::read_label_set(a.labels);
  if (lead) {
    std::fprintf(
        stderr, "train: loading %zu frames of %s%s\n", set.frames.size(), a.data.c_str(),
        world.size() > 1 ? (" on each of " + std::to_string(world.size()) + " ranks").c_str() : "");
  }
  // Sized by the loader's count: frames that were never annotated are not read.
  std::optional<Progress> load;
  const train::TrainingData data = train::load_training_data(
      a.data, set,
      [&](std::size_t done, std::size_t total) {
        if (!lead) {
          return;
        }
        if (!load) {
          load.emplace("load", total);
        }
        load->update(done);
      },
      o.threads);
  if (load) {
    load->finish();
  }
  if (lead && data.unannotated_frames > 0) {
    std::fprintf(stderr,
                 "train: %zu of %zu frames were never annotated (objects, no label) and are left "
                 "out; training on %zu\n",
                 data.unannotated_frames, set.frames.size(), data.samples.size());
  }
  if (lead) {
    std::fprintf(stderr, "train: %zu box labels, %zu cluster labels, %zu in the paste database\n",
                 data.box_labels, data.cluster_labels, data.database.size());
    std::filesystem::create_directories(o.out_dir);
    write_model_config(o.out_dir / "model_config.json", o.model);
  }

  const bool anchors = o.model.architecture == detectors::Architecture::anchor_pillar;
  const train::TrainResult r = train::train_detector(o, data, [&](const train::StepReport& s) {
    if (world.rank() == fail.rank && s.step == fail.step) {
      throw std::runtime_error("failing at step " + std::to_string(s.step) +
                               " as MIXSUP_TEST_FAIL_AT_STEP asks");
    }
    if (!lead) {
      return;
    }
    std::fprintf(stderr,
                 "train: epoch %d step %lld/%lld loss %.4f (%s %.4f, %s %.4f) "
                 "lr %.2e %.1f samples/s ETA %s\n",
                 s.epoch + 1, static_cast<long long>(s.step), static_cast<long long>(s.total_steps),
                 s.loss,
                 s.stage == 2 ? "second stage: score"
                 : anchors    ? "classification"
                              : "heatmap",
                 s.heatmap, s.stage == 2 ? "box" : (anchors ? "box" : "regression"), s.regression,
                 s.lr, s.samples_per_s, clock_text(s.eta_s).c_str());
  });
  if (!lead) {
    return;
  }
  if (r.finished) {
    std::printf("trained %lld steps%s, final loss %.4f; wrote %s\n",
                static_cast<long long>(r.steps), r.resumed ? " (resumed)" : "", r.last_loss,
                r.weights.string().c_str());
  } else {
    std::printf("stopped after step %lld; rerun the same command to resume from %s\n",
                static_cast<long long>(r.steps), r.checkpoint.string().c_str());
  }
}

void run_train(TrainArgs& a) {
  train::dist::World world;
  if (world.size() == 1) {
    train_on(a, world);  // errors reach main's handler, as ever
    return;
  }
  try {
    train_on(a, world);
  } catch (const std::exception& e) {
    // The other ranks may wait in a collective this one will never join: end them all.
    world.abort("mixsup train", e.what());
  }
}

}  // namespace

void add_train(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "train",
      "Train a pillar detector (centerpoint-pillar or anchor-pillar) with MixSup assignment "
      "(resumable)");
  auto a = std::make_shared<TrainArgs>();
  train::TrainOptions& o = a->options;
  cmd->add_option("--data", a->data, "Training data set folder (KITTI layout)")->required();
  cmd->add_option("--labels", a->labels, "Label set JSON (mixsup labels) of that data set")
      ->required();
  cmd->add_option("--out", a->out, "Run folder: checkpoint, log, weights")->required();
  cmd->add_option("--config", a->config,
                  "Model config JSON (fields as in model_config.json; missing ones default)");
  cmd->add_option("--architecture", a->architecture,
                  "centerpoint-pillar (centre-based assignment, docs/method.md section 3) or "
                  "anchor-pillar (SECOND's anchors, box-cluster IoU assignment, section 4), or "
                  "either with a second stage that refines its best proposals "
                  "(centerpoint-two-stage, anchor-two-stage: section 4's proposal assignment, "
                  "trained after the first stage); default: the model config's, "
                  "centerpoint-pillar without one")
      ->check(CLI::IsMember(
          {std::string(detectors::kCenterPointPillar), std::string(detectors::kAnchorPillar),
           std::string(detectors::kCenterPointTwoStage), std::string(detectors::kAnchorTwoStage)}));
  cmd->add_option("--refine-epochs", o.refine.epochs,
                  "Two-stage models: passes of the second stage over the training frames, after "
                  "the first stage's --epochs")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--epochs", o.epochs, "Passes over the training frames")->capture_default_str();
  cmd->add_option("--batch", o.batch_size, "Frames per step")->capture_default_str();
  cmd->add_option("--replicas", o.replicas,
                  "Data-parallel parts of a batch (the numbers depend on it)")
      ->capture_default_str();
  cmd->add_option("--threads", o.threads, "Threads (the numbers do not depend on it)")
      ->capture_default_str();
  cmd->add_option("--lr", o.max_lr, "Peak learning rate of the one-cycle schedule")
      ->capture_default_str();
  cmd->add_option("--weight-decay", o.weight_decay, "AdamW decoupled weight decay")
      ->capture_default_str();
  cmd->add_option("--regression-weight", o.loss.regression_weight,
                  "Weight of the L1 box loss against the heatmap focal loss")
      ->capture_default_str();
  cmd->add_option("--heading-weight", o.loss.regression.heading_weight,
                  "Share of the yaw loss that tells front from back (1: plain L1; the rest "
                  "forgives a reversed heading)")
      ->capture_default_str();
  cmd->add_flag("--direction", a->direction,
                "Add a direction output (a 2-bin classifier of the heading's half turn, learnt "
                "from box labels; the model config's backbone.direction_bins = 2)");
  cmd->add_option("--mount-height", a->mount_height,
                  "The training data's sensor height above the road in metres, recorded in the "
                  "weights (sensor.mount_height; the node places vehicle-frame clouds with it; "
                  "0: the model config's, KITTI's 1.73 by default)")
      ->check(CLI::Range(0.0F, 10.0F));
  cmd->add_flag("--translation-invariant", a->translation_invariant,
                "Leave the points' x and y out of the pillar features (the model config's "
                "point_features.absolute_xy = false): the weights then run on any grid, e.g. "
                "the full circle (mixsup export --grid); train it with --rotation 180");
  cmd->add_option("--rotation", a->rotation_deg,
                  "Global rotation augmentation: U[-deg, deg] about the sensor's z (default 45; "
                  "180 shows every view of the 360-degree scenes in the front grid)")
      ->check(CLI::Range(0.0, 180.0));
  cmd->add_option("--direction-weight", o.loss.direction_weight,
                  "Weight of the direction cross-entropy (models with a direction output)")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of initialisation, order and augmentation")
      ->capture_default_str();
  cmd->add_option("--checkpoint-every", o.checkpoint_every, "Steps between checkpoints")
      ->capture_default_str();
  cmd->add_option("--log-every", o.log_every, "Steps between progress lines")
      ->capture_default_str();
  cmd->add_option("--stop-after", a->stop_after,
                  "Stop after this many steps of this invocation (resume later)");
  cmd->add_flag("--no-augment", a->no_augment, "No augmentation at all");
  cmd->add_flag("--no-copy-paste", a->no_copy_paste, "Global augmentation only");
  cmd->add_flag("--object-noise", o.augment.object_noise.enabled,
                "Move and turn every box label with its points a little (SECOND's "
                "ground-truth noise: N(0, 0.25 m) per BEV axis, U[-9, 9] degrees)");
  cmd->add_flag("--sensor-augment", o.augment.sensor.enabled,
                "Augment for other sensors: drop every other elevation ring (30 % of samples), "
                "scale and jitter intensity and zero some, shift the whole sample up to "
                "0.25 m in z (boxes with it)");
  cmd->callback([a] { run_train(*a); });
}

}  // namespace mixsup::cli
