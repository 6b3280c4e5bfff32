// anchor-pillar from training to the vehicle: the trainer's eval forward decoded by
// decode_anchors, detectors::Inference on the exported file (what `mixsup detect` runs) and the
// runtime pipeline give the same detections on the same frames.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/anchor_decode.hpp"
#include "mixsup/detectors/inference.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/runtime/pipeline.hpp"

#include "pipeline_fixture.hpp"

namespace mixsup::runtime {
namespace {

TEST(AnchorPipeline, TrainerInferenceAndRuntimeGiveTheSameDetections) {
  const detectors::Config config = testing::tiny_anchor_config();
  train::GraphTrainerConfig tc;
  tc.replicas = 1;
  tc.threads = 1;
  tc.seed = 23;
  train::GraphTrainer trainer(detectors::build_graph(config), tc);
  // The output layers at a tenth of Kaiming's gain, as the training loop starts them, so the
  // boxes are of plausible sizes.
  for (const std::string_view head : {detectors::kAnchorClassOutput, detectors::kAnchorBoxOutput,
                                      detectors::kAnchorDirectionOutput}) {
    for (float& w : trainer.param(std::string(head) + ".weight").value) {
      w *= 0.1F;
    }
  }
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("anchor-pipeline-" + std::to_string(static_cast<unsigned long>(::getpid())) + ".mxw");
  train::export_frozen(trainer, path, detectors::kAnchorPillar, model::config_to_json(config));

  model::FrozenDetector model;
  const weights::Error e = model::load_frozen_detector(path, model);
  ASSERT_TRUE(e.ok()) << e.message();
  EXPECT_EQ(model.file.architecture(), "anchor-pillar");
  EXPECT_EQ(model.config.architecture, detectors::Architecture::anchor_pillar);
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
  const StartError se = Pipeline::create(std::move(for_pipeline), {}, pipeline);
  ASSERT_TRUE(se.ok()) << se.message;

  std::size_t total = 0;
  for (std::uint64_t f = 1; f <= 6; ++f) {
    const std::vector<geometry::Point> points = testing::synthetic_frame(300 + f, 300 + 150 * f);
    // Offline: Inference on the exported file.
    const detectors::InferenceBuffers b = storage.buffers();
    const detectors::InferenceResult r = inference.run(points, b);
    ASSERT_EQ(r.status, nn::Status::ok);
    const std::vector<Detection> offline(r.detections.begin(), r.detections.end());
    total += offline.size();

    // Training: the trainer's eval forward on the same pillars, decoded by the one decoder.
    const auto rows = static_cast<std::size_t>(r.pillars.points_kept);
    nn::ConstTensor features;
    ASSERT_EQ(
        nn::make_view(
            std::span<const float>(b.pillars.features.data(), rows * detectors::kPointFeatures),
            nn::Shape::matrix(r.pillars.points_kept, detectors::kPointFeatures), features),
        nn::Status::ok);
    const nn::ConstTensor tensors[] = {features};
    const nn::GraphInputs in{
        .tensors = tensors,
        .pillar_of_point = std::span<const std::int32_t>(b.pillars.pillar_of_point.data(), rows),
        .coords = std::span<const nn::BevCoord>(b.pillars.coords.data(),
                                                static_cast<std::size_t>(r.pillars.pillars)),
        .pillars = r.pillars.pillars,
    };
    const std::span<const nn::ConstTensor> out = trainer.forward_eval(in);
    ASSERT_EQ(out.size(), 3U);
    std::vector<Detection> trained(static_cast<std::size_t>(config.decode.post_max));
    const detectors::DecodeResult dr =
        detectors::decode_anchors(config, out[0], out[1], out[2], b.decode, trained);
    ASSERT_EQ(dr.status, nn::Status::ok);
    trained.resize(dr.count);
    testing::expect_same_detections(trained, offline, f, 1e-5F);

    // The vehicle: the pipeline on its arena.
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

TEST(AnchorPipeline, AHeaderThatContradictsItsConfigIsRefused) {
  const detectors::Config config = testing::tiny_anchor_config();
  train::GraphTrainerConfig tc;
  tc.replicas = 1;
  tc.threads = 1;
  const train::GraphTrainer trainer(detectors::build_graph(config), tc);
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("anchor-mislabelled-" + std::to_string(static_cast<unsigned long>(::getpid())) + ".mxw");
  train::export_frozen(trainer, path, detectors::kCenterPointPillar, model::config_to_json(config));
  model::FrozenDetector m;
  const weights::Error e = model::load_frozen_detector(path, m);
  std::filesystem::remove(path);
  EXPECT_EQ(e.code(), weights::ErrorCode::architecture_mismatch);
  EXPECT_NE(e.message().find("anchor-pillar"), std::string::npos) << e.message();
}

}  // namespace
}  // namespace mixsup::runtime
