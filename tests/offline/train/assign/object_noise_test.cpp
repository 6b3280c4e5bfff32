#include "mixsup/train/assign/object_noise.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "mixsup/geometry/footprint.hpp"
#include "mixsup/train/assign/error.hpp"
#include "mixsup/train/assign/gt_database.hpp"

#include "scene.hpp"

namespace mixsup::train {
namespace {

using testing::add_cluster;
using testing::fill_box;

// Two cars 1 m apart side by side, a pedestrian, a cluster 1.5 m in front of the first car and
// loose points far from everything.
Sample make_noise_scene() {
  Sample s;
  s.frame_id = "n";
  const geometry::Box boxes[] = {
      {12.0F, 3.0F, -1.0F, 4.0F, 1.8F, 1.5F, 0.0F},
      {12.0F, 5.8F, -1.0F, 4.0F, 1.8F, 1.5F, 0.05F},
      {25.0F, -7.0F, -0.9F, 0.7F, 0.6F, 1.7F, -2.9F},
  };
  for (int i = 0; i < 3; ++i) {
    fill_box(s.points, boxes[i], 4);
    s.boxes.push_back({i < 2 ? io::ObjectClass::car : io::ObjectClass::pedestrian, boxes[i]});
  }
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < 6; ++i) {
    ids.push_back(static_cast<std::uint32_t>(s.points.size()));
    s.points.push_back({15.5F + 0.1F * static_cast<float>(i), 3.0F, -1.0F, 0.2F});
  }
  add_cluster(s, io::ObjectClass::cyclist, ids);
  for (int i = 0; i < 10; ++i) {
    s.points.push_back({-20.0F + 2.0F * static_cast<float>(i), 30.0F, 0.0F, 0.0F});
  }
  return s;
}

// The point in the frame of box b: (u along the length, v across, z).
geometry::Vec3 local(const geometry::Box& b, const geometry::Point& p) {
  const float c = std::cos(b.yaw);
  const float s = std::sin(b.yaw);
  const float dx = p.x - b.x;
  const float dy = p.y - b.y;
  return {c * dx + s * dy, c * dy - s * dx, p.z - b.z};
}

TEST(ObjectNoiseTest, BoxesMoveWithTheirPointsAndNothingElseMoves) {
  const Sample base = make_noise_scene();
  ObjectNoiseConfig cfg;
  cfg.enabled = true;
  labels::Rng rng(7);
  int moved_boxes = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Sample s = base;
    const ObjectNoiseReport r = apply_object_noise(cfg, rng, s);
    EXPECT_EQ(r.moved + r.kept, 3U);
    ASSERT_EQ(s.points.size(), base.points.size());
    for (std::size_t k = 0; k < 3; ++k) {
      const geometry::Box& a = base.boxes[k].box;
      const geometry::Box& b = s.boxes[k].box;
      EXPECT_EQ(a.l, b.l);
      EXPECT_EQ(a.w, b.w);
      EXPECT_EQ(a.h, b.h);
      EXPECT_EQ(a.z, b.z);
      const double dyaw =
          std::remainder(static_cast<double>(b.yaw) - a.yaw, 2.0 * std::numbers::pi);
      EXPECT_LE(std::fabs(dyaw), cfg.max_rotation + 1e-6);
      moved_boxes += (a.x != b.x) ? 1 : 0;
      // The 64 points that fill box k keep their place in the box's own frame.
      for (std::size_t i = 64 * k; i < 64 * (k + 1); ++i) {
        const geometry::Vec3 before = local(a, base.points[i]);
        const geometry::Vec3 after = local(b, s.points[i]);
        EXPECT_NEAR(before.x, after.x, 1e-4);
        EXPECT_NEAR(before.y, after.y, 1e-4);
        EXPECT_EQ(before.z, after.z);
      }
    }
    for (std::size_t i = 192; i < base.points.size(); ++i) {  // cluster and loose points
      EXPECT_EQ(s.points[i].x, base.points[i].x);
      EXPECT_EQ(s.points[i].y, base.points[i].y);
    }
    EXPECT_EQ(s.clusters[0].centre.x, base.clusters[0].centre.x);
    // The rules of copy-paste hold after the move.
    for (std::size_t k = 0; k < 3; ++k) {
      for (std::size_t j = k + 1; j < 3; ++j) {
        EXPECT_EQ(geometry::intersection_area(geometry::bev_footprint(s.boxes[k].box),
                                              geometry::bev_footprint(s.boxes[j].box)),
                  0.0)
            << trial << " " << k << " " << j;
      }
      EXPECT_GT(bev_distance_to_box(s.boxes[k].box, s.clusters[0].centre.x, s.clusters[0].centre.y),
                s.clusters[0].radius);
    }
  }
  EXPECT_GT(moved_boxes, 30);  // of 60: the pedestrian is free, the cars mostly
}

TEST(ObjectNoiseTest, ABoxWithNoFreeDrawStaysWhereItIs) {
  Sample s = make_noise_scene();
  s.boxes[1].box.y = 4.0F;  // overlaps the first car by 0.8 m: no small move frees either
  const Sample before = s;
  ObjectNoiseConfig cfg;
  cfg.enabled = true;
  cfg.translation_std = 0.01;
  cfg.max_rotation = 0.0;
  cfg.tries = 5;
  labels::Rng rng(3);
  const ObjectNoiseReport r = apply_object_noise(cfg, rng, s);
  EXPECT_EQ(r.kept, 2U);
  EXPECT_EQ(r.moved, 1U);
  EXPECT_EQ(s.boxes[0].box.x, before.boxes[0].box.x);
  EXPECT_EQ(s.boxes[1].box.y, before.boxes[1].box.y);
  EXPECT_NE(s.boxes[2].box.x, before.boxes[2].box.x);
  EXPECT_EQ(s.points[0].x, before.points[0].x);
  EXPECT_EQ(r.moved_points, 64U);
}

TEST(ObjectNoiseTest, TheSameSeedGivesTheSameSample) {
  ObjectNoiseConfig cfg;
  cfg.enabled = true;
  Sample a = make_noise_scene();
  Sample b = make_noise_scene();
  labels::Rng ra(11);
  labels::Rng rb(11);
  (void)apply_object_noise(cfg, ra, a);
  (void)apply_object_noise(cfg, rb, b);
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].x, b.points[i].x);
    EXPECT_EQ(a.points[i].y, b.points[i].y);
  }
  for (std::size_t k = 0; k < a.boxes.size(); ++k) {
    EXPECT_EQ(a.boxes[k].box.yaw, b.boxes[k].box.yaw);
  }
}

TEST(ObjectNoiseTest, RefusesBadConfigAndABadClusterId) {
  labels::Rng rng(1);
  Sample s = make_noise_scene();
  ObjectNoiseConfig c;
  c.translation_std = -1.0;
  EXPECT_THROW((void)apply_object_noise(c, rng, s), AssignError);
  c = {};
  c.max_rotation = std::nan("");
  EXPECT_THROW((void)apply_object_noise(c, rng, s), AssignError);
  c = {};
  c.tries = 0;
  EXPECT_THROW((void)apply_object_noise(c, rng, s), AssignError);
  c = {};
  s.clusters[0].point_ids.push_back(1000000U);
  EXPECT_THROW((void)apply_object_noise(c, rng, s), AssignError);
}

}  // namespace
}  // namespace mixsup::train
