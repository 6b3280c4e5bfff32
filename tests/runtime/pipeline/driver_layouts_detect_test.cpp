// The same scene in every driver layout of tests/io/dds/driver_layouts.hpp, read by the node's
// reader code (parse_layout + read_points with the driver's documented options), gives the
// same detections as mixsup's float layout: scores within 1e-4.

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"
#include "mixsup/detectors/inference.hpp"
#include "mixsup/model/detector_file.hpp"

#include "driver_layouts.hpp"
#include "pipeline_fixture.hpp"

namespace mixsup::runtime {
namespace {

using dds::testing::driver_layouts;
using dds::testing::ScenePoint;

class DriverLayoutsDetect : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = testing::write_random_weights(testing::tiny_config(), "layouts", 23);
    ASSERT_TRUE(model::load_frozen_detector(path_, model_).ok());
    inference_ = std::make_unique<detectors::Inference>(model_.config, model_.graph);
    std::string problem;
    ASSERT_EQ(inference_->bind(
                  [&](std::string_view name) {
                    const weights::TensorInfo* t = model_.file.find(name);
                    return t == nullptr ? std::span<const float>{} : t->floats();
                  },
                  &problem),
              nn::Status::ok)
        << problem;
    storage_ = std::make_unique<detectors::InferenceStorage>(*inference_);
  }
  void TearDown() override { std::filesystem::remove(path_); }

  std::vector<detectors::Detection> detect(std::span<const geometry::Point> points) {
    const detectors::InferenceResult r = inference_->run(points, storage_->buffers());
    EXPECT_EQ(r.status, nn::Status::ok);
    return {r.detections.begin(), r.detections.end()};
  }

  std::filesystem::path path_;
  model::FrozenDetector model_;
  std::unique_ptr<detectors::Inference> inference_;
  std::unique_ptr<detectors::InferenceStorage> storage_;
};

// A synthetic frame as a scene: reflectance quantised to the 0..255 codes every layout holds.
std::vector<ScenePoint> scene_of(const std::vector<geometry::Point>& frame) {
  std::vector<ScenePoint> out;
  for (const geometry::Point& p : frame) {
    const long k = std::lround(std::fmin(std::fmax(p.intensity, 0.0F), 1.0F) * 255.0F);
    out.push_back({p.x, p.y, p.z, static_cast<std::uint8_t>(k)});
  }
  return out;
}

std::vector<geometry::Point> read(const dds::PointCloud2Msg& msg,
                                  const dds::IntensityOptions& options) {
  dds::CloudLayout layout;
  EXPECT_EQ(dds::parse_layout(msg, 1'000'000, layout, options), dds::CloudFault::none);
  std::vector<geometry::Point> out(msg.width);
  dds::ReadStats stats;
  out.resize(dds::read_points(msg, layout, out, stats));
  EXPECT_EQ(stats.intensity_clamped, 0U);
  return out;
}

TEST_F(DriverLayoutsDetect, EveryLayoutGivesTheFloatLayoutsDetections) {
  const auto layouts = driver_layouts();
  ASSERT_EQ(layouts[0].name, "float reference");
  std::size_t compared = 0;
  for (std::uint64_t f = 0; f < 4; ++f) {
    const std::vector<ScenePoint> scene = scene_of(testing::synthetic_frame(500 + f, 1500));
    dds::Sample<dds::PointCloud2Msg> ref_msg;
    dds::testing::make_driver_cloud(ref_msg.get(), layouts[0], scene, false);
    const std::vector<detectors::Detection> want = detect(read(ref_msg.get(), {}));
    ASSERT_FALSE(want.empty()) << "frame " << f;
    for (const dds::testing::DriverLayout& layout : layouts) {
      for (const bool big : {false, true}) {
        SCOPED_TRACE(layout.name + (big ? " big-endian" : "") + ", frame " + std::to_string(f));
        dds::Sample<dds::PointCloud2Msg> msg;
        dds::testing::make_driver_cloud(msg.get(), layout, scene, big);
        const std::vector<detectors::Detection> got = detect(read(msg.get(), layout.options));
        ASSERT_EQ(got.size(), want.size());
        for (std::size_t i = 0; i < got.size(); ++i) {
          EXPECT_EQ(got[i].cls, want[i].cls) << i;
          EXPECT_NEAR(got[i].score, want[i].score, 1e-4F) << i;
          EXPECT_NEAR(got[i].box.x, want[i].box.x, 1e-4F) << i;
          EXPECT_NEAR(got[i].box.y, want[i].box.y, 1e-4F) << i;
          // A size is the exp of a regressed log: aarch64 moved one by 6.7e-4 m of ~4 m.
          EXPECT_NEAR(got[i].box.l, want[i].box.l, 1e-3F * want[i].box.l) << i;
        }
        compared += got.size();
      }
    }
  }
  EXPECT_GT(compared, 100U);
}

TEST_F(DriverLayoutsDetect, RawUint8IntensityWouldHaveChangedTheDetections) {
  // The test can fail: feeding the Autoware layout's raw 0..255 (scale 1) changes the output.
  const auto layouts = driver_layouts();
  ASSERT_EQ(layouts[1].name, "Autoware PointXYZIRC");
  const std::vector<ScenePoint> scene = scene_of(testing::synthetic_frame(501, 1500));
  dds::Sample<dds::PointCloud2Msg> msg;
  dds::testing::make_driver_cloud(msg.get(), layouts[1], scene, false);
  const std::vector<detectors::Detection> good = detect(read(msg.get(), {}));
  dds::CloudLayout layout;
  ASSERT_EQ(dds::parse_layout(msg.get(), 1'000'000, layout, {.scale = 1.0F}),
            dds::CloudFault::none);
  std::vector<geometry::Point> raw(msg->width);
  dds::ReadStats stats;
  raw.resize(dds::read_points(msg.get(), layout, raw, stats));
  EXPECT_GT(stats.intensity_clamped, 0U);  // clamped to 1: counted
  const std::vector<detectors::Detection> bad = detect(raw);
  bool differs = bad.size() != good.size();
  for (std::size_t i = 0; !differs && i < good.size(); ++i) {
    differs = std::fabs(bad[i].score - good[i].score) > 1e-4F;
  }
  EXPECT_TRUE(differs);
}

TEST_F(DriverLayoutsDetect, CullingToTheGridOnCopyKeepsTheDetectionsAndTheSector) {
  // 6,000 points past the grid's far edge come first in the cloud; the room is the model's
  // max_points (2,048). Culled on copy, the in-grid points all fit and the detections are
  // bit-identical to the frame's own; copied as they come, the room fills with the far points.
  const detectors::PillarGrid& g = model_.config.grid;
  const std::vector<geometry::Point> frame = testing::synthetic_frame(777, 1500);
  std::vector<geometry::Point> in_grid;
  for (const geometry::Point& p : frame) {
    if (p.x >= g.x_min && p.x < g.x_max && p.y >= g.y_min && p.y < g.y_max && p.z >= g.z_min &&
        p.z < g.z_max) {
      in_grid.push_back(p);
    }
  }
  std::vector<geometry::Point> cloud;
  for (int i = 0; i < 6000; ++i) {
    cloud.push_back({g.x_max + 1.0F + 0.001F * static_cast<float>(i), 0.0F, -1.0F, 0.5F});
  }
  cloud.insert(cloud.end(), frame.begin(), frame.end());
  dds::Sample<dds::PointCloud2Msg> msg;
  ASSERT_TRUE(dds::reserve_point_cloud(msg.get(), static_cast<std::uint32_t>(cloud.size())));
  ASSERT_EQ(dds::fill_cloud(cloud, 0, "lidar", msg.get()), cloud.size());
  dds::CloudLayout layout;
  ASSERT_EQ(dds::parse_layout(msg.get(), 1'000'000, layout), dds::CloudFault::none);
  const auto room = static_cast<std::size_t>(model_.config.capacity.max_points);
  ASSERT_LT(in_grid.size(), room);

  std::vector<geometry::Point> culled(room);
  dds::ReadStats stats;
  const dds::PointBox box{.x_min = g.x_min,
                          .x_max = g.x_max,
                          .y_min = g.y_min,
                          .y_max = g.y_max,
                          .z_min = g.z_min,
                          .z_max = g.z_max};
  culled.resize(dds::read_points(msg.get(), layout, box, culled, stats));
  EXPECT_EQ(culled.size(), in_grid.size());
  EXPECT_EQ(stats.outside, cloud.size() - in_grid.size());
  EXPECT_EQ(stats.over_capacity, 0U);
  const std::vector<detectors::Detection> want = detect(frame);
  const std::vector<detectors::Detection> got = detect(culled);
  ASSERT_FALSE(want.empty());
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].score, want[i].score) << i;
    EXPECT_EQ(got[i].box.x, want[i].box.x) << i;
    EXPECT_EQ(got[i].cls, want[i].cls) << i;
  }

  std::vector<geometry::Point> uncut(room);
  uncut.resize(dds::read_points(msg.get(), layout, uncut, stats));
  EXPECT_EQ(stats.over_capacity, cloud.size() - room);
  EXPECT_NE(detect(uncut).size(), want.size());  // nothing in the grid reached the network
}

}  // namespace
}  // namespace mixsup::runtime
