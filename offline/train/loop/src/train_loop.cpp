#include "mixsup/train/loop/train_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "mixsup/detectors/architecture.hpp"
#include "mixsup/model/config_json.hpp"
#include "mixsup/train/dist/gradient_exchange.hpp"
#include "mixsup/train/error.hpp"
#include "mixsup/train/graph_export.hpp"
#include "mixsup/train/graph_trainer.hpp"
#include "mixsup/train/loop/prepared_batch.hpp"
#include "mixsup/train/loop/step_rate.hpp"

#include "parallel.hpp"
#include "refine_train.hpp"
#include "seeds.hpp"

namespace mixsup::train {
namespace {

using nlohmann::json;

using detail::mix;
constexpr std::uint64_t kEpochOrder = 1;
constexpr std::uint64_t kSampleAugment = 2;
constexpr float kOutputInitScale = 0.1F;

std::vector<std::size_t> epoch_order(std::uint64_t seed, int epoch, std::size_t n) {
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    order[i] = i;
  }
  labels::Rng rng(mix(seed, kEpochOrder, static_cast<std::uint64_t>(epoch)));
  for (std::size_t i = n; i > 1; --i) {  // Fisher-Yates
    std::swap(order[i - 1], order[labels::uniform_index(rng, i)]);
  }
  return order;
}

void check(const TrainOptions& o, const TrainingData& data) {
  if (const std::string_view p = detectors::validate(o.model); !p.empty()) {
    throw TrainError("train: model config: " + std::string(p));
  }
  if (o.epochs < 1 || o.batch_size < 1 || o.replicas < 1 || o.threads < 1) {
    throw TrainError("train: epochs, batch_size, replicas and threads must be >= 1");
  }
  if (o.batch_size % o.replicas != 0) {
    throw TrainError("train: batch_size (" + std::to_string(o.batch_size) +
                     ") must be a multiple of replicas (" + std::to_string(o.replicas) + ")");
  }
  if (data.samples.size() < static_cast<std::size_t>(o.batch_size)) {
    throw TrainError("train: " + std::to_string(data.samples.size()) +
                     " training frames, fewer than one batch of " + std::to_string(o.batch_size));
  }
  if (!(o.max_lr > 0.0) || o.weight_decay < 0.0 || o.max_grad_norm < 0.0) {
    throw TrainError("train: max_lr must be > 0, weight_decay and max_grad_norm >= 0");
  }
  if (!(o.loss.regression_weight > 0.0) || !std::isfinite(o.loss.regression_weight)) {
    throw TrainError("train: regression_weight must be finite and > 0");
  }
  if (!(o.loss.regression.heading_weight >= 0.0 && o.loss.regression.heading_weight <= 1.0)) {
    throw TrainError("train: heading_weight must lie in [0, 1]");
  }
  if (!(o.loss.direction_weight >= 0.0) || !std::isfinite(o.loss.direction_weight)) {
    throw TrainError("train: direction_weight must be finite and >= 0");
  }
  if (o.model.architecture == detectors::Architecture::anchor_pillar) {
    const AnchorLossConfig& a = o.anchor_loss;
    bool ok = a.alpha > 0.0 && a.alpha < 1.0 && a.gamma >= 0.0 && a.beta > 0.0 &&
              a.regression_weight >= 0.0 && a.direction_weight >= 0.0 && std::isfinite(a.gamma) &&
              std::isfinite(a.beta) && std::isfinite(a.regression_weight) &&
              std::isfinite(a.direction_weight);
    for (const double w : a.code_weights) {
      ok = ok && w >= 0.0 && std::isfinite(w);
    }
    if (!ok) {
      throw TrainError(
          "train: anchor loss: need alpha in (0, 1), gamma >= 0, beta > 0 and finite weights >= 0");
    }
  }
  if (o.checkpoint_every < 1 || o.log_every < 1) {
    throw TrainError("train: checkpoint_every and log_every must be >= 1");
  }
  if (o.out_dir.empty()) {
    throw TrainError("train: no output folder");
  }
}

}  // namespace

std::string options_fingerprint(const TrainOptions& o) {
  const GlobalAugmentConfig& g = o.augment.global;
  json j = {
      {"model", json::parse(model::config_to_json(o.model))},
      {"augmentation", o.augmentation},
      {"copy_paste", o.augment.copy_paste},
      {"paste_attempts", o.augment.paste.attempts},
      {"object_noise",
       {o.augment.object_noise.enabled, o.augment.object_noise.translation_std,
        o.augment.object_noise.max_rotation, o.augment.object_noise.tries}},
      {"flip", g.flip_probability},
      {"rotation", g.max_rotation},
      {"scale", {g.min_scale, g.max_scale}},
      {"min_radius", o.min_radius},
      {"focal", {o.loss.focal.alpha, o.loss.focal.beta, o.loss.focal.clamp}},
      {"regression_weights", o.loss.regression.weights},
      {"regression_weight", o.loss.regression_weight},
      {"heading_weight", o.loss.regression.heading_weight},
      {"epochs", o.epochs},
      {"batch_size", o.batch_size},
      {"replicas", o.replicas},
      {"max_lr", o.max_lr},
      {"weight_decay", o.weight_decay},
      {"max_grad_norm", o.max_grad_norm},
      {"seed", o.seed},
  };
  // Only where it matters, so runs without a direction output keep their fingerprints.
  if (o.model.backbone.direction_bins == 2) {
    j["direction_weight"] = o.loss.direction_weight;
  }
  if (o.model.architecture == detectors::Architecture::anchor_pillar) {  // likewise
    const AnchorLossConfig& a = o.anchor_loss;
    j["anchor_loss"] = {a.alpha,           a.gamma, a.beta, a.code_weights, a.regression_weight,
                        a.direction_weight};
  }
  if (o.model.refine.enabled) {  // likewise
    const TrainOptions::RefineTraining& r = o.refine;
    const ProposalAssignConfig& p = r.proposals;
    j["refine_training"] = {
        r.epochs,           p.regression_iou, p.soft_low,      p.soft_high,
        p.samples,          p.positive_share, r.box_loss.beta, r.box_loss.code_weights,
        r.regression_weight};
  }
  if (o.augment.sensor.enabled) {  // likewise: older runs resume with their fingerprints
    const SensorAugmentConfig& s = o.augment.sensor;
    j["sensor_augment"] = {s.beam_probability,    s.min_bin_deg,         s.max_bin_deg,
                           s.min_intensity_scale, s.max_intensity_scale, s.intensity_jitter,
                           s.max_zero_share,      s.max_mount_shift};
  }
  return j.dump();
}

TrainResult train_detector(const TrainOptions& o, const TrainingData& data,
                           const StepCallback& on_step) {
  check(o, data);
  dist::GradientExchange* const exchange =
      o.exchange != nullptr && o.exchange->size() > 1 ? o.exchange : nullptr;
  // Rank 0 writes; the others only compute (the run folder is shared).
  const bool writes = exchange == nullptr || exchange->rank() == 0;
  const dist::ReplicaRange share =
      exchange != nullptr ? dist::local_replicas(o.replicas, exchange->rank(), exchange->size())
                          : dist::ReplicaRange{.first = 0, .count = o.replicas};
  if (exchange != nullptr) {
    dist::require_same(*exchange, "the training options",
                       options_fingerprint(o) + "/" +
                           std::to_string(o.stop_after_steps.value_or(0)) + "/" +
                           std::to_string(data.samples.size()));
  }
  const std::size_t n = data.samples.size();
  const auto batch = static_cast<std::size_t>(o.batch_size);
  const std::int64_t per_epoch = static_cast<std::int64_t>(n / batch);  // the rest is dropped
  const std::int64_t total = per_epoch * o.epochs;

  GraphTrainerConfig tc;
  tc.replicas = o.replicas;
  tc.threads = o.threads;
  tc.seed = o.seed;
  tc.adam.weight_decay = o.weight_decay;
  tc.adam.decoupled = true;
  if (total >= 2) {
    tc.schedule.total_steps = total;
  }
  tc.schedule.max_lr = o.max_lr;
  tc.max_grad_norm = o.max_grad_norm;
  tc.exchange = exchange;
  GraphTrainer trainer(detectors::build_graph(o.model), tc);
  // Kaiming's gain suits layers followed by ReLU; the two output layers have none, and at full
  // gain their logits spread so wide that the first steps only unlearn confident false peaks
  // (an initial focal loss in the hundreds). A tenth of it starts the logits near their bias.
  const bool anchors = o.model.architecture == detectors::Architecture::anchor_pillar;
  const bool direction = o.model.backbone.direction_bins == 2;
  const std::array<std::string_view, 3> heads =
      anchors
          ? std::array<std::string_view, 3>{detectors::kAnchorClassOutput,
                                            detectors::kAnchorBoxOutput,
                                            detectors::kAnchorDirectionOutput}
          : std::array<std::string_view, 3>{detectors::kHeatmapOutput, detectors::kRegressionOutput,
                                            detectors::kDirectionOutput};
  for (const std::string_view head : heads) {
    if (head == detectors::kDirectionOutput && !direction) {
      continue;
    }
    for (float& w : trainer.param(std::string(head) + ".weight").value) {
      w *= kOutputInitScale;
    }
  }

  std::filesystem::create_directories(o.out_dir);
  TrainResult result;
  result.checkpoint = o.out_dir / "checkpoint.bin";
  const std::string fingerprint = options_fingerprint(o);
  std::int64_t step = 0;
  if (std::filesystem::exists(result.checkpoint)) {
    const json extra = json::parse(trainer.load_checkpoint(result.checkpoint));
    if (extra.value("fingerprint", std::string()) != fingerprint) {
      throw TrainError("train: " + result.checkpoint.string() +
                       " belongs to a run with other options; use another --out or delete it");
    }
    step = extra.at("step").get<std::int64_t>();
    result.resumed = true;
  }
  if (exchange != nullptr) {
    // A rank that found no checkpoint (or another one) would start elsewhere in the run.
    dist::require_same(*exchange,
                       "the step resumed from (" + result.checkpoint.string() +
                           " must be one file every rank reads)",
                       std::to_string(step));
  }

  const AssignConfig assign_config = assign_config_for(o.model, o.min_radius);
  validate(assign_config);
  if (anchors) {
    validate(anchor_assign_config_for(o.model));
  }
  const AugmentConfig* augment = o.augmentation ? &o.augment : nullptr;
  const int threads = std::max(1, o.threads);
  std::vector<PrepareScratch> scratch;
  for (int t = 0; t < threads; ++t) {
    scratch.emplace_back(o.model);
  }
  const std::size_t per_replica = batch / static_cast<std::size_t>(o.replicas);
  // This process's samples of a batch: those of its replicas.
  const std::size_t local_first = static_cast<std::size_t>(share.first) * per_replica;
  const std::size_t local_samples = static_cast<std::size_t>(share.count) * per_replica;
  std::vector<PreparedSample> prepared(local_samples);
  std::vector<ReplicaInputs> replica_inputs(static_cast<std::size_t>(share.count));
  std::vector<nn::GraphInputs> inputs(static_cast<std::size_t>(share.count));
  std::vector<double> hm_loss(static_cast<std::size_t>(o.replicas));
  std::vector<double> reg_loss(static_cast<std::size_t>(o.replicas));
  // Per sample, the three outputs' sizes (anchor-pillar: per anchor 1, 7 and 2 channels).
  const std::size_t pixels = assign_config.geometry.pixels();
  const std::size_t per_cell = anchors ? detectors::kAnchorsPerCell : 1;
  const std::size_t hm_size = pixels * (anchors ? per_cell : kNumHeatmapChannels);
  const std::size_t reg_size =
      pixels * (anchors ? per_cell * detectors::kAnchorResiduals : kNumRegressionChannels);
  const std::size_t dir_size = pixels * per_cell * 2;

  std::ofstream log;
  if (writes) {
    log.open(o.out_dir / "train_log.tsv", std::ios::app);
  }
  if (writes && !result.resumed) {
    log << "step\tepoch\tloss\theatmap\tregression\tlr\n";
  }
  std::vector<std::size_t> order;
  int order_epoch = -1;
  const auto started = std::chrono::steady_clock::now();
  StepRate rate;
  rate.mark(0.0, 0);
  std::int64_t done_here = 0;
  double last = 0.0;
  while (step < total) {
    const int epoch = static_cast<int>(step / per_epoch);
    if (epoch != order_epoch) {
      order = epoch_order(o.seed, epoch, n);
      order_epoch = epoch;
    }
    const auto first = static_cast<std::size_t>(step % per_epoch) * batch;

    // Prepare the batch: sample k on thread k % threads, each with its own seed.
    detail::for_each_strided(local_samples, threads, [&](std::size_t k, std::size_t t) {
      const std::size_t index = order[first + local_first + k];
      const std::uint64_t seed =
          mix(o.seed, kSampleAugment, static_cast<std::uint64_t>(epoch) << 32 | index);
      prepare_sample(o.model, assign_config, augment, &data.database, seed, data.samples[index],
                     scratch[t], prepared[k]);
    });

    // The whole batch's counts, summed in sample order on every rank. anchor-pillar:
    // classification over positives of both kinds, geometry over box-matched positives
    // (docs/method.md section 4), over the whole batch as CenterPoint's normalisers.
    std::vector<double> counts;
    for (const PreparedSample& p : prepared) {
      counts.push_back(
          static_cast<double>(anchors ? p.anchor_targets.positives : p.targets.num_peaks));
      counts.push_back(
          static_cast<double>(anchors ? p.anchor_targets.box_positives : p.targets.num_box_labels));
    }
    if (exchange != nullptr) {
      counts = dist::allgather(*exchange, std::span<const double>(counts));
    }
    double peaks = 0.0;
    double boxes = 0.0;
    for (std::size_t k = 0; k < counts.size(); k += 2) {
      peaks += counts[k];
      boxes += counts[k + 1];
    }
    peaks = std::max(1.0, peaks);
    boxes = std::max(1.0, boxes);
    for (std::size_t r = 0; r < replica_inputs.size(); ++r) {
      std::vector<const PreparedSample*> mine;
      for (std::size_t k = 0; k < per_replica; ++k) {
        mine.push_back(&prepared[r * per_replica + k]);
      }
      replica_inputs[r].build(mine);
      inputs[r] = replica_inputs[r].inputs();
    }

    // Each sample's loss is normalised by the whole batch's peaks and box labels (CenterPoint's
    // batch normalisers), so the replica sum is the batch loss.
    const ReplicaLoss loss = [&](int replica, std::span<const nn::ConstTensor> outputs,
                                 std::span<const nn::Tensor> grads) {
      const auto r = static_cast<std::size_t>(replica);
      const std::size_t local = r - static_cast<std::size_t>(share.first);
      double hm = 0.0;
      double reg = 0.0;
      double dir = 0.0;
      if (anchors) {
        const AnchorLossConfig& a = o.anchor_loss;
        for (std::size_t k = 0; k < per_replica; ++k) {
          const AnchorTargets& t = prepared[r * per_replica + k].anchor_targets;
          const std::span<float> g_cls = grads[0].span().subspan(k * hm_size, hm_size);
          const std::span<float> g_box = grads[1].span().subspan(k * reg_size, reg_size);
          const std::span<float> g_dir = grads[2].span().subspan(k * dir_size, dir_size);
          hm += anchor_focal_loss(outputs[0].span().subspan(k * hm_size, hm_size), t.labels, peaks,
                                  a, g_cls);
          reg += anchor_box_loss(outputs[1].span().subspan(k * reg_size, reg_size), t.entries,
                                 boxes, a, g_box);
          dir += anchor_direction_loss(outputs[2].span().subspan(k * dir_size, dir_size), t.entries,
                                       boxes, g_dir);
          for (float& g : g_box) {
            g *= static_cast<float>(a.regression_weight);
          }
          for (float& g : g_dir) {
            g *= static_cast<float>(a.direction_weight);
          }
        }
        hm_loss[r] = hm;
        reg_loss[r] = reg;
        return hm + a.regression_weight * reg + a.direction_weight * dir;
      }
      for (std::size_t k = 0; k < per_replica; ++k) {
        const Targets& t = prepared[local * per_replica + k].targets;
        const std::span<const float> logits = outputs[0].span().subspan(k * hm_size, hm_size);
        const std::span<const float> regression = outputs[1].span().subspan(k * reg_size, reg_size);
        const std::span<float> g_hm = grads[0].span().subspan(k * hm_size, hm_size);
        const std::span<float> g_reg = grads[1].span().subspan(k * reg_size, reg_size);
        hm += focal_loss(logits, t.heatmap, peaks, o.loss.focal, g_hm);
        reg += l1_loss(regression, t.entries, boxes, o.loss.regression, g_reg);
        for (float& g : g_reg) {
          g *= static_cast<float>(o.loss.regression_weight);
        }
        if (direction) {
          const std::span<float> g_dir = grads[2].span().subspan(k * dir_size, dir_size);
          dir += direction_loss(outputs[2].span().subspan(k * dir_size, dir_size), t.entries, boxes,
                                g_dir);
          for (float& g : g_dir) {
            g *= static_cast<float>(o.loss.direction_weight);
          }
        }
      }
      hm_loss[r] = hm;
      reg_loss[r] = reg;
      return hm + o.loss.regression_weight * reg + o.loss.direction_weight * dir;
    };
    const double lr = trainer.learning_rate(trainer.steps_done());
    last = trainer.step(inputs, loss);
    ++step;
    ++done_here;
    if (exchange != nullptr) {  // the other ranks' replicas' parts of the loss, for the log
      std::vector<double> parts;
      for (int r = share.first; r < share.first + share.count; ++r) {
        parts.push_back(hm_loss[static_cast<std::size_t>(r)]);
        parts.push_back(reg_loss[static_cast<std::size_t>(r)]);
      }
      parts = dist::allgather(*exchange, std::span<const double>(parts));
      for (std::size_t r = 0; r < hm_loss.size(); ++r) {
        hm_loss[r] = parts[2 * r];
        reg_loss[r] = parts[2 * r + 1];
      }
    }

    double hm = 0.0;
    double reg = 0.0;
    for (std::size_t r = 0; r < hm_loss.size(); ++r) {
      hm += hm_loss[r];
      reg += reg_loss[r];
    }
    if (writes) {
      log << step << '\t' << epoch << '\t' << last << '\t' << hm << '\t' << reg << '\t' << lr
          << '\n';
    }
    if (on_step && (step % o.log_every == 0 || step == total)) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      rate.mark(elapsed, done_here);
      const double steps_per_s = rate.steps_per_s();
      on_step({.epoch = epoch,
               .step = step,
               .total_steps = total,
               .loss = last,
               .heatmap = hm,
               .regression = reg,
               .lr = lr,
               .samples_per_s = steps_per_s * static_cast<double>(o.batch_size),
               .eta_s = steps_per_s > 0.0 ? static_cast<double>(total - step) / steps_per_s : 0.0});
    }
    const bool epoch_end = step % per_epoch == 0;
    const bool stopping = o.stop_after_steps.has_value() && done_here >= *o.stop_after_steps;
    if (writes && (step % o.checkpoint_every == 0 || epoch_end || stopping || step == total)) {
      log.flush();
      trainer.save_checkpoint(result.checkpoint,
                              json{{"fingerprint", fingerprint}, {"step", step}}.dump());
    }
    if (stopping && step < total) {
      break;
    }
  }
  result.steps = step;
  result.last_loss = last;
  result.finished = step == total;
  if (result.finished) {
    result.weights = o.out_dir / "weights.mixsupw";
  }
  if (result.finished && o.model.refine.enabled) {
    // Stage by stage: the second stage learns on the finished first stage's proposals, as it
    // will meet them at inference (docs/method.md section 4, "Training").
    std::vector<FrozenTensor> tensors = frozen_tensors(trainer);
    std::vector<FrozenTensor> second =
        detail::train_refine_stage(o, data, tensors, total, writes ? on_step : StepCallback{});
    tensors.insert(tensors.end(), std::make_move_iterator(second.begin()),
                   std::make_move_iterator(second.end()));
    if (writes) {
      write_frozen(tensors, result.weights, detectors::model_name(o.model),
                   model::config_to_json(o.model));
    }
  } else if (result.finished && writes) {
    export_frozen(trainer, result.weights, detectors::model_name(o.model),
                  model::config_to_json(o.model));
  }
  return result;
}

}  // namespace mixsup::train
