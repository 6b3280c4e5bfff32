#include "mixsup/train/assign/sensor_augment.hpp"

#include <cmath>
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include "mixsup/train/assign/augment.hpp"
#include "mixsup/train/assign/error.hpp"

namespace mixsup::train {
namespace {

// Points on 64 rings (elevations 0.4 degrees apart) in every direction, a box and a cluster
// whose points are some of them.
Sample ring_scene() {
  Sample s;
  s.frame_id = "rings";
  for (int ring = 0; ring < 64; ++ring) {
    const double e = (-24.0 + 0.4 * ring) * std::numbers::pi / 180.0;
    for (int a = 0; a < 360; a += 2) {
      const double az = a * std::numbers::pi / 180.0;
      const double r = 20.0;
      s.points.push_back({static_cast<float>(r * std::cos(e) * std::cos(az)),
                          static_cast<float>(r * std::cos(e) * std::sin(az)),
                          static_cast<float>(r * std::sin(e)), 0.4F});
    }
  }
  s.boxes.push_back({io::ObjectClass::car, {10.0F, 2.0F, -1.0F, 4.0F, 1.7F, 1.5F, 0.3F}});
  SampleCluster c;
  for (std::uint32_t i = 0; i < 400; i += 3) {
    c.point_ids.push_back(i);
  }
  s.clusters.push_back(c);
  refresh_cluster_centres(s);
  return s;
}

TEST(SensorAugmentTest, DisabledDrawsNothingAndChangesNothing) {
  Sample s = ring_scene();
  const Sample before = s;
  labels::Rng rng(7);
  labels::Rng untouched(7);
  const SensorAugmentReport r = apply_sensor_augment(SensorAugmentConfig{}, rng, s);
  EXPECT_FALSE(r.beams_dropped);
  EXPECT_EQ(s.points.size(), before.points.size());
  EXPECT_EQ(labels::uniform01(rng), labels::uniform01(untouched));
}

TEST(SensorAugmentTest, BeamSubsamplingDropsAlternateRingsAndKeepsClustersConsistent) {
  SensorAugmentConfig cfg;
  cfg.enabled = true;
  cfg.beam_probability = 1.0;
  cfg.min_bin_deg = 0.4;  // one ring per bin
  cfg.max_bin_deg = 0.4;
  cfg.max_mount_shift = 0.0;
  Sample s = ring_scene();
  const std::size_t n = s.points.size();
  labels::Rng rng(3);
  const SensorAugmentReport r = apply_sensor_augment(cfg, rng, s);
  ASSERT_TRUE(r.beams_dropped);
  EXPECT_EQ(r.points_dropped + s.points.size(), n);
  // Half the rings survive, whole: the kept elevations are 32 distinct rings, none adjacent.
  std::set<long> rings;
  for (const geometry::Point& p : s.points) {
    const double e = std::atan2(p.z, std::hypot(p.x, p.y)) * 180.0 / std::numbers::pi;
    rings.insert(std::lround((e + 24.0) / 0.4));
  }
  EXPECT_EQ(rings.size(), 32U);
  for (const long k : rings) {
    EXPECT_EQ(rings.count(k + 1), 0U) << k;
  }
  // Cluster ids point at kept points only, ascending, and the centre follows them.
  const SampleCluster& c = s.clusters[0];
  ASSERT_FALSE(c.point_ids.empty());
  for (std::size_t i = 1; i < c.point_ids.size(); ++i) {
    EXPECT_LT(c.point_ids[i - 1], c.point_ids[i]);
  }
  EXPECT_LT(c.point_ids.back(), s.points.size());
}

TEST(SensorAugmentTest, IntensityStaysInRangeAndTheMountShiftMovesEverythingAlike) {
  SensorAugmentConfig cfg;
  cfg.enabled = true;
  cfg.beam_probability = 0.0;
  cfg.max_zero_share = 0.5;
  Sample s = ring_scene();
  const Sample before = s;
  labels::Rng rng(11);
  const SensorAugmentReport r = apply_sensor_augment(cfg, rng, s);
  ASSERT_EQ(s.points.size(), before.points.size());
  EXPECT_NE(r.mount_shift, 0.0);
  EXPECT_LE(std::abs(r.mount_shift), cfg.max_mount_shift);
  std::size_t zeros = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    EXPECT_NEAR(s.points[i].z - before.points[i].z, r.mount_shift, 1e-5);
    EXPECT_EQ(s.points[i].x, before.points[i].x);
    EXPECT_GE(s.points[i].intensity, 0.0F);
    EXPECT_LE(s.points[i].intensity, 1.0F);
    zeros += s.points[i].intensity == 0.0F ? 1 : 0;
  }
  EXPECT_GT(zeros, 0U);
  EXPECT_NEAR(s.boxes[0].box.z - before.boxes[0].box.z, r.mount_shift, 1e-5);
  EXPECT_NEAR(s.clusters[0].centre.z - before.clusters[0].centre.z, r.mount_shift, 1e-5);
  // The same seed, the same sample.
  Sample again = ring_scene();
  labels::Rng rng2(11);
  (void)apply_sensor_augment(cfg, rng2, again);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    ASSERT_EQ(s.points[i].intensity, again.points[i].intensity);
  }
}

TEST(SensorAugmentTest, BadConfigurationsAreRefused) {
  SensorAugmentConfig c;
  c.beam_probability = 1.5;
  EXPECT_THROW(validate(c), AssignError);
  c = {};
  c.min_bin_deg = 0.0;
  EXPECT_THROW(validate(c), AssignError);
  c = {};
  c.min_intensity_scale = 2.0;
  EXPECT_THROW(validate(c), AssignError);
  c = {};
  c.max_mount_shift = -0.1;
  EXPECT_THROW(validate(c), AssignError);
  EXPECT_NO_THROW(validate(SensorAugmentConfig{}));
}

}  // namespace
}  // namespace mixsup::train
