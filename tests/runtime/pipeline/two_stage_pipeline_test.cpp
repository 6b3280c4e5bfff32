// A two-stage model from training to the vehicle: the trainers' eval forwards (first stage,
// decode, RoI pooling, second stage, refined decoding), detectors::Inference on the written
// file (what `mixsup detect` runs) and the runtime pipeline give the same detections.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/inference.hpp"
#include "mixsup/detectors/refine.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/runtime/pipeline.hpp"

#include "pipeline_fixture.hpp"

namespace mixsup::runtime {
namespace {

TEST(TwoStagePipeline, TrainerInferenceAndRuntimeGiveTheSameDetections) {
  const detectors::Config config = testing::tiny_two_stage_config();
  train::GraphTrainerConfig tc;
  tc.replicas = 1;
  tc.threads = 1;
  tc.seed = 29;
  train::GraphTrainer first(detectors::build_graph(config), tc);
  tc.seed = 30;
  train::GraphTrainer second(detectors::build_refine_graph(config), tc);
  for (const std::string_view head : {detectors::kHeatmapOutput, detectors::kRegressionOutput}) {
    for (float& w : first.param(std::string(head) + ".weight").value) {
      w *= 0.1F;
    }
  }
  for (const std::string_view head : {detectors::kRoiScoreOutput, detectors::kRoiBoxOutput}) {
    for (float& w : second.param(std::string(head) + ".weight").value) {
      w *= 0.1F;
    }
  }
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("two-stage-pipeline-" + std::to_string(static_cast<unsigned long>(::getpid())) + ".mxw");
  testing::write_two_stage(first, second, path, config);

  model::FrozenDetector model;
  const weights::Error e = model::load_frozen_detector(path, model);
  ASSERT_TRUE(e.ok()) << e.message();
  EXPECT_EQ(model.file.architecture(), "centerpoint-two-stage");
  EXPECT_TRUE(model.config.refine.enabled);
  detectors::Inference inference(model.config, model.graph);
  std::string problem;
  ASSERT_EQ(inference.bind(
                [&](std::string_view name) {
                  const weights::TensorInfo* t = model.file.find(name);
                  return t == nullptr ? std::span<const float>{} : t->floats();
                },
                &problem),
            nn::Status::ok)
      << problem;
  detectors::InferenceStorage storage(inference);
  std::unique_ptr<Pipeline> pipeline;
  model::FrozenDetector for_pipeline;
  ASSERT_TRUE(model::load_frozen_detector(path, for_pipeline).ok());
  std::filesystem::remove(path);
  ASSERT_TRUE(Pipeline::create(std::move(for_pipeline), {}, pipeline).ok());

  detectors::InferenceStorage trainer_storage(inference);  // the trainer path's own buffers
  std::size_t total = 0;
  for (std::uint64_t f = 1; f <= 6; ++f) {
    const std::vector<geometry::Point> points = testing::synthetic_frame(500 + f, 400 + 150 * f);
    const detectors::InferenceBuffers b = storage.buffers();
    const detectors::InferenceResult r = inference.run(points, b);
    ASSERT_EQ(r.status, nn::Status::ok);
    const std::vector<Detection> offline(r.detections.begin(), r.detections.end());
    total += offline.size();

    // Training: both trainers' eval forwards around the one decoder and the one pooling.
    const detectors::InferenceBuffers t = trainer_storage.buffers();
    const detectors::PillarStats ps = inference.preprocess(points, t);
    const auto rows = static_cast<std::size_t>(ps.points_kept);
    nn::ConstTensor features;
    ASSERT_EQ(nn::make_view(std::span<const float>(t.pillars.features.data(),
                                                   rows * detectors::kPointFeatures),
                            nn::Shape::matrix(ps.points_kept, detectors::kPointFeatures), features),
              nn::Status::ok);
    const nn::ConstTensor tensors[] = {features};
    const nn::GraphInputs in{
        .tensors = tensors,
        .pillar_of_point = std::span<const std::int32_t>(t.pillars.pillar_of_point.data(), rows),
        .coords = std::span<const nn::BevCoord>(t.pillars.coords.data(),
                                                static_cast<std::size_t>(ps.pillars)),
        .pillars = ps.pillars,
    };
    const std::span<const nn::ConstTensor> out = first.forward_eval(in);
    ASSERT_EQ(out.size(), 3U);  // heatmap, regression, the BEV features
    std::vector<Detection> proposals(static_cast<std::size_t>(config.decode.post_max));
    const detectors::DecodeResult dr =
        detectors::decode(config, out[0], out[1], t.decode, proposals);
    ASSERT_EQ(dr.status, nn::Status::ok);
    proposals.resize(std::min(dr.count, static_cast<std::size_t>(config.refine.proposals)));
    const detectors::RoiPoolResult pooled = detectors::pool_rois(
        config, out[2], proposals,
        std::span<const float>(t.pillars.features.data(), rows * detectors::kPointFeatures),
        detectors::kPointFeatures, t.roi);
    ASSERT_EQ(pooled.status, nn::Status::ok);
    std::vector<Detection> trained(proposals.size());
    if (!proposals.empty()) {
      nn::ConstTensor grid;
      nn::ConstTensor roi_points;
      const std::size_t per = detectors::roi_grid_features(config);
      ASSERT_EQ(nn::make_view(std::span<const float>(t.roi.grid.data(), proposals.size() * per),
                              nn::Shape::matrix(static_cast<std::ptrdiff_t>(proposals.size()),
                                                static_cast<std::ptrdiff_t>(per)),
                              grid),
                nn::Status::ok);
      const auto prow = static_cast<std::size_t>(pooled.points);
      ASSERT_EQ(
          nn::make_view(
              std::span<const float>(t.roi.points.data(), prow * detectors::kRoiPointFeatures),
              nn::Shape::matrix(pooled.points, detectors::kRoiPointFeatures), roi_points),
          nn::Status::ok);
      const nn::ConstTensor roi_in[] = {grid, roi_points};
      const nn::GraphInputs rin{
          .tensors = roi_in,
          .pillar_of_point = std::span<const std::int32_t>(t.roi.point_roi.data(), prow),
          .coords = {},
          .pillars = static_cast<std::ptrdiff_t>(proposals.size()),
      };
      const std::span<const nn::ConstTensor> rout = second.forward_eval(rin);
      ASSERT_EQ(rout.size(), 2U);
      trained.resize(
          detectors::refine_detections(proposals, rout[0].span(), rout[1].span(), trained));
    }
    testing::expect_same_detections(trained, offline, f, 1e-5F);

    ASSERT_EQ(pipeline->submit_points(points, f), Status::ok);
    ASSERT_EQ(pipeline->process_one(), Status::ok);
    DetectionSlot slot;
    ASSERT_EQ(pipeline->take_detections(slot), Status::ok);
    const std::vector<Detection> runtime(slot.items().begin(), slot.items().end());
    EXPECT_EQ(pipeline->release_detections(slot), Status::ok);
    testing::expect_same_detections(runtime, offline, f, 1e-6F);
  }
  EXPECT_GT(total, 6U) << "the comparison compared something";
}

}  // namespace
}  // namespace mixsup::runtime
