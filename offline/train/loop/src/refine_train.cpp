#include "refine_train.hpp"

#include <algorithm>
#include <chrono>
#include <map>
#include <string>

#include "mixsup/detectors/architecture.hpp"
#include "mixsup/detectors/inference.hpp"
#include "mixsup/detectors/refine.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/train/assign/anchor_loss.hpp"
#include "mixsup/train/assign/refine_loss.hpp"
#include "mixsup/train/error.hpp"
#include "mixsup/train/graph_trainer.hpp"

#include "seeds.hpp"

namespace mixsup::train::detail {
namespace {

constexpr std::uint64_t kRefineOrder = 11;
constexpr std::uint64_t kRefineSample = 12;
constexpr float kRefineOutputInitScale = 0.1F;

// One replica's sampled proposals of a step, in the refine graph's input form.
struct ReplicaRois {
  nn::AlignedBuffer grid, points;
  std::vector<std::int32_t> point_roi;
  std::vector<float> score_targets;
  std::vector<AnchorRegressionEntry> entries;
  std::size_t rows = 0, point_rows = 0;
  nn::ConstTensor tensors[2];

  void clear() {
    rows = point_rows = 0;
    point_roi.clear();
    score_targets.clear();
    entries.clear();
  }
};

}  // namespace

std::vector<FrozenTensor> train_refine_stage(const TrainOptions& o, const TrainingData& data,
                                             std::span<const FrozenTensor> stage1,
                                             std::int64_t step_offset,
                                             const StepCallback& on_step) {
  const TrainOptions::RefineTraining& rt = o.refine;
  validate(rt.proposals);
  if (rt.epochs < 1 || !(rt.regression_weight >= 0.0)) {
    throw TrainError("train: refine epochs must be >= 1 and its regression weight >= 0");
  }
  const detectors::Config& model = o.model;
  const std::size_t n = data.samples.size();
  const auto batch = static_cast<std::size_t>(o.batch_size);
  const auto per_epoch = static_cast<std::int64_t>(n / batch);
  const std::int64_t total = per_epoch * rt.epochs;

  GraphTrainerConfig tc;
  tc.replicas = o.replicas;
  tc.threads = o.threads;
  tc.seed = o.seed + 1;
  tc.adam.weight_decay = o.weight_decay;
  tc.adam.decoupled = true;
  if (total >= 2) {
    tc.schedule.total_steps = total;
  }
  tc.schedule.max_lr = o.max_lr;
  tc.max_grad_norm = o.max_grad_norm;
  GraphTrainer trainer(detectors::build_refine_graph(model), tc);
  for (const std::string_view head : {detectors::kRoiScoreOutput, detectors::kRoiBoxOutput}) {
    for (float& w : trainer.param(std::string(head) + ".weight").value) {
      w *= kRefineOutputInitScale;
    }
  }

  // The frozen first stage, run as inference runs it. The refine graph inside Inference is
  // bound to the initial tensors only to satisfy bind(); training never runs it.
  detectors::Inference inference(model, detectors::build_graph(model));
  std::map<std::string, std::span<const float>, std::less<>> tensors;
  for (const FrozenTensor& t : stage1) {
    tensors[t.name] = t.data;
  }
  const std::vector<FrozenTensor> initial = frozen_tensors(trainer);
  for (const FrozenTensor& t : initial) {
    tensors[t.name] = t.data;
  }
  std::string problem;
  if (inference.bind(
          [&](std::string_view name) {
            const auto it = tensors.find(name);
            return it == tensors.end() ? std::span<const float>{} : it->second;
          },
          &problem) != nn::Status::ok) {
    throw TrainError("train: the first stage's tensors do not bind: " + problem);
  }
  detectors::InferenceStorage storage(inference);
  const detectors::InferenceBuffers buffers = storage.buffers();

  const std::size_t per_replica = batch / static_cast<std::size_t>(o.replicas);
  const std::size_t per_roi = detectors::roi_grid_features(model);
  const auto cap_points = static_cast<std::size_t>(model.refine.max_points);
  const std::size_t rows_cap = per_replica * static_cast<std::size_t>(rt.proposals.samples);
  std::vector<ReplicaRois> rois(static_cast<std::size_t>(o.replicas));
  for (ReplicaRois& r : rois) {
    r.grid = nn::AlignedBuffer(nn::aligned_floats(rows_cap * per_roi));
    r.points =
        nn::AlignedBuffer(nn::aligned_floats(rows_cap * cap_points * detectors::kRoiPointFeatures));
  }
  std::vector<nn::GraphInputs> inputs(rois.size());
  std::vector<detectors::Detection> chosen;

  std::int64_t step = 0;
  double score_sum = 0.0;
  double box_sum = 0.0;
  const auto started = std::chrono::steady_clock::now();
  while (step < total) {
    const int epoch = static_cast<int>(step / per_epoch);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) {
      order[i] = i;
    }
    labels::Rng order_rng(mix(o.seed, kRefineOrder, static_cast<std::uint64_t>(epoch)));
    for (std::size_t i = n; i > 1; --i) {
      std::swap(order[i - 1], order[labels::uniform_index(order_rng, i)]);
    }
    for (std::int64_t s = 0; s < per_epoch; ++s, ++step) {
      double sampled = 0.0;
      double boxed = 0.0;
      bool empty_replica = false;
      for (std::size_t r = 0; r < rois.size(); ++r) {
        ReplicaRois& rr = rois[r];
        rr.clear();
        for (std::size_t k = 0; k < per_replica; ++k) {
          const std::size_t index =
              order[static_cast<std::size_t>(s) * batch + r * per_replica + k];
          const Sample& sample = data.samples[index];
          const detectors::PillarStats ps = inference.preprocess(sample.points, buffers);
          if (inference.network(ps, buffers) != nn::Status::ok) {
            throw TrainError("train: the first stage failed on frame " + sample.frame_id);
          }
          const detectors::DecodeResult dr = inference.propose(buffers);
          const std::size_t count =
              std::min(dr.count, static_cast<std::size_t>(model.refine.proposals));
          const std::span<const detectors::Detection> proposals(buffers.detections.data(), count);
          const std::vector<ProposalTarget> targets =
              assign_proposals(sample, proposals, rt.proposals);
          const std::vector<std::uint32_t> picked = sample_proposals(
              targets, rt.proposals,
              mix(o.seed, kRefineSample, static_cast<std::uint64_t>(epoch) << 32 | index));
          chosen.clear();
          for (const std::uint32_t p : picked) {
            chosen.push_back(proposals[p]);
          }
          const detectors::RoiPoolResult pooled = inference.pool(chosen, buffers);
          if (pooled.status != nn::Status::ok) {
            throw TrainError("train: RoI pooling failed on frame " + sample.frame_id);
          }
          std::copy_n(buffers.roi.grid.begin(), chosen.size() * per_roi,
                      rr.grid.span().begin() + static_cast<std::ptrdiff_t>(rr.rows * per_roi));
          const auto point_floats =
              static_cast<std::size_t>(pooled.points) * detectors::kRoiPointFeatures;
          std::copy_n(buffers.roi.points.begin(), point_floats,
                      rr.points.span().begin() + static_cast<std::ptrdiff_t>(
                                                     rr.point_rows * detectors::kRoiPointFeatures));
          for (std::int32_t p = 0; p < pooled.points; ++p) {
            rr.point_roi.push_back(buffers.roi.point_roi[static_cast<std::size_t>(p)] +
                                   static_cast<std::int32_t>(rr.rows));
          }
          for (std::size_t j = 0; j < picked.size(); ++j) {
            const ProposalTarget& t = targets[picked[j]];
            rr.score_targets.push_back(t.score);
            if (t.regress) {
              rr.entries.push_back({.anchor = static_cast<std::uint32_t>(rr.rows + j),
                                    .cls = static_cast<io::ObjectClass>(proposals[picked[j]].cls),
                                    .target = t.residuals,
                                    .direction = 0});
            }
          }
          rr.rows += chosen.size();
          rr.point_rows += static_cast<std::size_t>(pooled.points);
        }
        sampled += static_cast<double>(rr.rows);
        boxed += static_cast<double>(rr.entries.size());
        empty_replica = empty_replica || rr.rows == 0;
        static_cast<void>(
            nn::make_view(std::span<const float>(rr.grid.span().data(), rr.rows * per_roi),
                          nn::Shape::matrix(static_cast<std::ptrdiff_t>(rr.rows),
                                            static_cast<std::ptrdiff_t>(per_roi)),
                          rr.tensors[0]));
        static_cast<void>(
            nn::make_view(std::span<const float>(rr.points.span().data(),
                                                 rr.point_rows * detectors::kRoiPointFeatures),
                          nn::Shape::matrix(static_cast<std::ptrdiff_t>(rr.point_rows),
                                            detectors::kRoiPointFeatures),
                          rr.tensors[1]));
        inputs[r] = {.tensors = rr.tensors,
                     .pillar_of_point = rr.point_roi,
                     .coords = {},
                     .pillars = static_cast<std::ptrdiff_t>(rr.rows),
                     .batch = 1};
      }
      // A replica without a proposal (a first stage that found nothing) has nothing to learn
      // from; the step is skipped rather than run on empty tensors.
      if (empty_replica) {
        continue;
      }
      std::vector<double> score_part(rois.size()), box_part(rois.size());
      const ReplicaLoss loss = [&](int replica, std::span<const nn::ConstTensor> outputs,
                                   std::span<const nn::Tensor> grads) {
        const auto r = static_cast<std::size_t>(replica);
        const ReplicaRois& rr = rois[r];
        score_part[r] =
            soft_score_loss(outputs[0].span(), rr.score_targets, sampled, grads[0].span());
        box_part[r] =
            anchor_box_loss(outputs[1].span(), rr.entries, boxed, rt.box_loss, grads[1].span());
        for (float& g : grads[1].span()) {
          g *= static_cast<float>(rt.regression_weight);
        }
        return score_part[r] + rt.regression_weight * box_part[r];
      };
      const double lr = trainer.learning_rate(trainer.steps_done());
      const double last = trainer.step(inputs, loss);
      score_sum = 0.0;
      box_sum = 0.0;
      for (std::size_t r = 0; r < rois.size(); ++r) {
        score_sum += score_part[r];
        box_sum += box_part[r];
      }
      if (on_step && ((step + 1) % o.log_every == 0 || step + 1 == total)) {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        const double rate = elapsed > 0.0 ? static_cast<double>(step + 1) / elapsed : 0.0;
        on_step({.epoch = epoch,
                 .step = step_offset + step + 1,
                 .total_steps = step_offset + total,
                 .loss = last,
                 .heatmap = score_sum,
                 .regression = box_sum,
                 .lr = lr,
                 .samples_per_s = rate * static_cast<double>(o.batch_size),
                 .eta_s = rate > 0.0 ? static_cast<double>(total - step - 1) / rate : 0.0,
                 .stage = 2});
      }
    }
  }
  return frozen_tensors(trainer);
}

}  // namespace mixsup::train::detail
