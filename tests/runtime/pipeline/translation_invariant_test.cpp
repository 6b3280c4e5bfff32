// Weights without the points' x and y among their pillar features (point_features.absolute_xy
// false) detect the same objects wherever their grid lies: a cloud and its grid moved together by
// whole cells of the coarsest block give the same scores, and boxes moved by the same amount. With
// PointPillars' x and y they do not, which is why `mixsup export --grid` refuses such weights.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/inference.hpp"
#include "mixsup/model/detector_file.hpp"

#include "pipeline_fixture.hpp"

namespace mixsup::runtime {
namespace {

// Three stride-2 blocks of 0.32 m pillars: 2.56 m keeps every layer's cells aligned.
constexpr float kShiftX = 3 * 2.56F;
constexpr float kShiftY = -2 * 2.56F;

std::vector<detectors::Detection> detect_moved(const std::filesystem::path& weights,
                                               std::vector<geometry::Point> points, float dx,
                                               float dy) {
  model::FrozenDetector model;
  const weights::Error e = model::load_frozen_detector(weights, model);
  EXPECT_TRUE(e.ok()) << e.message();
  detectors::Config config = model.config;
  config.grid.x_min += dx;
  config.grid.x_max += dx;
  config.grid.y_min += dy;
  config.grid.y_max += dy;
  detectors::Inference inference(config, model.graph);
  EXPECT_EQ(inference.bind([&](std::string_view name) {
    const weights::TensorInfo* t = model.file.find(name);
    return t == nullptr ? std::span<const float>{} : t->floats();
  }),
            nn::Status::ok);
  detectors::InferenceStorage storage(inference);
  for (geometry::Point& p : points) {
    p.x += dx;
    p.y += dy;
  }
  const detectors::InferenceResult r = inference.run(points, storage.buffers());
  EXPECT_EQ(r.status, nn::Status::ok);
  return {r.detections.begin(), r.detections.end()};
}

TEST(TranslationInvariantWeights, DetectTheSameObjectsOnAMovedGrid) {
  detectors::Config config = testing::tiny_config();
  config.point_features.absolute_xy = false;
  const std::filesystem::path path = testing::write_random_weights(config, "moved-grid", 31);
  std::size_t compared = 0;
  for (std::uint64_t f = 1; f <= 4; ++f) {
    const std::vector<geometry::Point> points = testing::synthetic_frame(500 + f, 900);
    const std::vector<detectors::Detection> here = detect_moved(path, points, 0.0F, 0.0F);
    const std::vector<detectors::Detection> there = detect_moved(path, points, kShiftX, kShiftY);
    ASSERT_EQ(here.size(), there.size()) << "frame " << f;
    for (std::size_t i = 0; i < here.size(); ++i) {
      EXPECT_EQ(here[i].cls, there[i].cls);
      EXPECT_NEAR(here[i].score, there[i].score, 1e-5F) << "frame " << f << " detection " << i;
      EXPECT_NEAR(here[i].box.x + kShiftX, there[i].box.x, 1e-4F);
      EXPECT_NEAR(here[i].box.y + kShiftY, there[i].box.y, 1e-4F);
      EXPECT_NEAR(here[i].box.z, there[i].box.z, 1e-5F);
      EXPECT_NEAR(here[i].box.l, there[i].box.l, 1e-5F);
      // The centre offsets of a moved grid round differently in float; atan2 of small random
      // sin / cos outputs magnifies that.
      EXPECT_NEAR(here[i].box.yaw, there[i].box.yaw, 1e-3F);
    }
    compared += here.size();
  }
  std::filesystem::remove(path);
  EXPECT_GT(compared, 4U) << "the comparison compared something";
}

TEST(TranslationInvariantWeights, PointPillarsFeaturesTellTheGridApart) {
  const detectors::Config config = testing::tiny_config();  // absolute_xy: PointPillars' own
  ASSERT_TRUE(config.point_features.absolute_xy);
  const std::filesystem::path path = testing::write_random_weights(config, "moved-grid-xy", 31);
  float largest = 0.0F;
  for (std::uint64_t f = 1; f <= 4; ++f) {
    const std::vector<geometry::Point> points = testing::synthetic_frame(500 + f, 900);
    const std::vector<detectors::Detection> here = detect_moved(path, points, 0.0F, 0.0F);
    const std::vector<detectors::Detection> there = detect_moved(path, points, kShiftX, kShiftY);
    if (here.size() != there.size()) {
      largest = 1.0F;
      continue;
    }
    for (std::size_t i = 0; i < here.size(); ++i) {
      largest = std::max(largest, std::fabs(here[i].score - there[i].score));
    }
  }
  std::filesystem::remove(path);
  EXPECT_GT(largest, 1e-3F);
}

}  // namespace
}  // namespace mixsup::runtime
