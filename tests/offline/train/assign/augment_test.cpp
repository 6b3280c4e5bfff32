#include "mixsup/train/assign/augment.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/labels/cluster.hpp"
#include "mixsup/train/assign/assign.hpp"
#include "mixsup/train/assign/error.hpp"

#include "scene.hpp"

namespace mixsup::train {
namespace {

using testing::add_cluster;
using testing::fill_box;

// Three boxes filled with points, a cluster of an L-shaped point set (the visible sides of a
// car), and some loose points outside everything.
Sample make_scene() {
  Sample s;
  s.frame_id = "x";
  const geometry::Box boxes[] = {
      {12.0F, 3.0F, -1.0F, 4.2F, 1.8F, 1.5F, 0.4F},
      {25.0F, -7.0F, -0.9F, 0.7F, 0.6F, 1.7F, -2.9F},
      {8.0F, -12.0F, -0.8F, 1.8F, 0.6F, 1.7F, 3.1F},
  };
  for (int i = 0; i < 3; ++i) {
    fill_box(s.points, boxes[i], 4);
    s.boxes.push_back({static_cast<io::ObjectClass>(i), boxes[i]});
  }
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < 10; ++i) {  // the rear side, then the left side, of a car at (30, 10)
    ids.push_back(static_cast<std::uint32_t>(s.points.size()));
    s.points.push_back({28.0F, 9.1F + 0.18F * static_cast<float>(i), -1.0F, 0.2F});
    ids.push_back(static_cast<std::uint32_t>(s.points.size()));
    s.points.push_back({28.0F + 0.4F * static_cast<float>(i), 10.9F, -0.5F, 0.2F});
  }
  add_cluster(s, io::ObjectClass::car, ids);
  for (int i = 0; i < 20; ++i) {
    s.points.push_back({-20.0F + 2.0F * static_cast<float>(i), 30.0F, 0.0F, 0.0F});
  }
  return s;
}

std::vector<std::vector<std::uint8_t>> inside_masks(const Sample& s, float margin) {
  std::vector<std::vector<std::uint8_t>> masks;
  for (const SampleBox& b : s.boxes) {
    std::vector<std::uint8_t> m(s.points.size());
    (void)geometry::points_in_box(s.points, b.box, geometry::Region::box3d, margin, m);
    masks.push_back(m);
  }
  return masks;
}

TEST(GlobalAugmentTest, PointsStayInsideAndOutsideTheirBoxes) {
  const Sample base = make_scene();
  // Points fill the boxes a quarter step (>= 0.075 m) from their faces; loose ones are far.
  const auto strict = inside_masks(base, -0.02F);
  const auto loose = inside_masks(base, 0.02F);
  ASSERT_EQ(strict, loose);
  GlobalAugmentConfig cfg;
  cfg.flip_probability = 0.5;
  labels::Rng rng(42);
  int flips = 0;
  for (int trial = 0; trial < 16; ++trial) {
    Sample s = base;
    const GlobalTransform t = draw_global_transform(cfg, rng);
    flips += t.flip ? 1 : 0;
    EXPECT_LE(std::fabs(t.rotation), std::numbers::pi / 4.0);
    EXPECT_GE(t.scale, 0.95);
    EXPECT_LT(t.scale, 1.05);
    apply_global_transform(t, s);
    // Margins scale with the sample: 0.02 m becomes at least 0.019 m.
    EXPECT_EQ(inside_masks(s, -0.015F), strict) << trial;
    EXPECT_EQ(inside_masks(s, 0.015F), strict) << trial;
    for (const SampleBox& b : s.boxes) {
      EXPECT_GT(b.box.yaw, -std::numbers::pi_v<float> - 1e-6F);
      EXPECT_LE(b.box.yaw, std::numbers::pi_v<float> + 1e-6F);
    }
  }
  EXPECT_GT(flips, 0);
  EXPECT_LT(flips, 16);
}

TEST(GlobalAugmentTest, FlipMirrorsYAndYaw) {
  Sample s = make_scene();
  const Sample before = s;
  apply_global_transform({true, 0.0, 1.0}, s);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    EXPECT_EQ(s.points[i].x, before.points[i].x);
    EXPECT_EQ(s.points[i].y, -before.points[i].y);
    EXPECT_EQ(s.points[i].z, before.points[i].z);
  }
  for (std::size_t i = 0; i < s.boxes.size(); ++i) {
    EXPECT_EQ(s.boxes[i].box.y, -before.boxes[i].box.y);
    EXPECT_NEAR(s.boxes[i].box.yaw, -before.boxes[i].box.yaw, 1e-6);
  }
  EXPECT_FLOAT_EQ(s.clusters[0].centre.y, -before.clusters[0].centre.y);
  EXPECT_FLOAT_EQ(s.clusters[0].radius, before.clusters[0].radius);
}

TEST(GlobalAugmentTest, ScalingScalesSizesAndTheClusterRadiusBeyondItsMargin) {
  Sample s = make_scene();
  SampleCluster bare;  // no point ids: moved as a point
  bare.cls = io::ObjectClass::cyclist;
  bare.centre = {10.0F, -4.0F, -1.0F};
  bare.radius = 1.25F;
  s.clusters.push_back(bare);
  const Sample before = s;
  apply_global_transform({false, 0.0, 1.04}, s);
  EXPECT_NEAR(s.boxes[0].box.l, 1.04 * before.boxes[0].box.l, 1e-5);
  EXPECT_NEAR(s.boxes[0].box.h, 1.04 * before.boxes[0].box.h, 1e-5);
  EXPECT_NEAR(s.boxes[0].box.x, 1.04 * before.boxes[0].box.x, 1e-5);
  EXPECT_NEAR(s.clusters[1].centre.x, 10.4, 1e-5);
  EXPECT_NEAR(s.clusters[1].radius, 1.0 * 1.04 + 0.25, 1e-6);
  // With points: the radius is recomputed, which is the same rule.
  EXPECT_NEAR(s.clusters[0].radius, (before.clusters[0].radius - 0.25) * 1.04 + 0.25, 1e-5);
}

TEST(GlobalAugmentTest, RotationRecomputesTheClusterCentreFromItsPoints) {
  Sample s = make_scene();
  const geometry::Vec3 old = s.clusters[0].centre;
  const double a = std::numbers::pi / 4.0;
  apply_global_transform({false, a, 1.0}, s);
  // Independent reference: the extents' midpoint of the moved points.
  float lo_x = 1e9F;
  float hi_x = -1e9F;
  float lo_y = 1e9F;
  float hi_y = -1e9F;
  for (const std::uint32_t id : s.clusters[0].point_ids) {
    lo_x = std::min(lo_x, s.points[id].x);
    hi_x = std::max(hi_x, s.points[id].x);
    lo_y = std::min(lo_y, s.points[id].y);
    hi_y = std::max(hi_y, s.points[id].y);
  }
  EXPECT_NEAR(s.clusters[0].centre.x, 0.5 * (lo_x + hi_x), 1e-5);
  EXPECT_NEAR(s.clusters[0].centre.y, 0.5 * (lo_y + hi_y), 1e-5);
  // Not the rotated old centre: an L shape's box midpoint moves by ~0.4 m under 45 degrees.
  const double rx = std::cos(a) * old.x - std::sin(a) * old.y;
  const double ry = std::sin(a) * old.x + std::cos(a) * old.y;
  EXPECT_GT(std::hypot(s.clusters[0].centre.x - rx, s.clusters[0].centre.y - ry), 0.2);
  // And the assignment then puts the cluster's peak at that recomputed centre.
  AssignConfig cfg;
  cfg.geometry = {0.0F, -10.0F, 0.5F, 200, 200};
  const Targets t = assign(s, cfg);
  const auto px = pixel_of(cfg.geometry, s.clusters[0].centre.x, s.clusters[0].centre.y);
  ASSERT_TRUE(px.has_value());
  EXPECT_EQ(
      t.heatmap[(static_cast<std::size_t>(px->row) * 200 + static_cast<std::size_t>(px->col)) * 3],
      1.0F);
}

TEST(GlobalAugmentTest, RefusesBadConfig) {
  labels::Rng rng(1);
  GlobalAugmentConfig c;
  c.flip_probability = 1.5;
  EXPECT_THROW((void)draw_global_transform(c, rng), AssignError);
  c = {};
  c.min_scale = 1.1;
  EXPECT_THROW((void)draw_global_transform(c, rng), AssignError);
  c = {};
  c.max_rotation = -0.1;
  EXPECT_THROW((void)draw_global_transform(c, rng), AssignError);
}

bool same(const Sample& a, const Sample& b) {
  if (a.points.size() != b.points.size() || a.boxes.size() != b.boxes.size() ||
      a.clusters.size() != b.clusters.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    if (a.points[i].x != b.points[i].x || a.points[i].y != b.points[i].y ||
        a.points[i].z != b.points[i].z) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.boxes.size(); ++i) {
    if (a.boxes[i].box.x != b.boxes[i].box.x || a.boxes[i].box.yaw != b.boxes[i].box.yaw ||
        a.boxes[i].box.l != b.boxes[i].box.l) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.clusters.size(); ++i) {
    if (a.clusters[i].centre.x != b.clusters[i].centre.x ||
        a.clusters[i].radius != b.clusters[i].radius) {
      return false;
    }
  }
  return true;
}

TEST(AugmentTest, SameSeedSameSampleAndPastesBecomeBoxes) {
  GtDatabase db;
  for (int i = 0; i < 12; ++i) {
    DatabaseEntry e;
    e.cls = io::ObjectClass::car;
    e.box = {-30.0F + 5.0F * static_cast<float>(i), 20.0F, -1.0F, 4.0F, 1.8F, 1.5F, 0.0F};
    for (int k = 0; k < 5; ++k) {
      e.points.push_back({0.3F * static_cast<float>(k) - 0.6F, 0.0F, 0.0F, 0.7F});
    }
    db.add(std::move(e));
  }
  const Sample base = make_scene();
  AugmentConfig cfg;
  cfg.paste.attempts = {4, 0, 0};
  const auto run = [&](std::uint64_t seed, AugmentReport* report) {
    Sample s = base;
    labels::Rng rng(seed);
    const AugmentReport r = augment(cfg, &db, rng, s);
    if (report != nullptr) {
      *report = r;
    }
    return s;
  };
  AugmentReport r;
  const Sample a = run(5, &r);
  EXPECT_EQ(r.paste.pasted[0], 4U);  // nothing in the way at y = 20
  EXPECT_EQ(a.boxes.size(), base.boxes.size() + 4);
  EXPECT_EQ(a.clusters.size(), base.clusters.size());
  EXPECT_EQ(a.points.size(), base.points.size() + 20);
  EXPECT_TRUE(same(a, run(5, nullptr)));
  EXPECT_FALSE(same(a, run(6, nullptr)));
  // Without a database only the global transform runs.
  Sample s = base;
  labels::Rng rng(5);
  const AugmentReport g = augment(cfg, nullptr, rng, s);
  EXPECT_EQ(g.paste.attempted[0], 0U);
  EXPECT_EQ(s.boxes.size(), base.boxes.size());
}

TEST(SampleTest, FromAFrameAndItsLabels) {
  io::Frame f;
  f.id = "000001";
  const geometry::Box b{5.0F, 1.0F, -1.0F, 4.0F, 1.8F, 1.5F, 0.0F};
  fill_box(f.points, b, 3);
  const geometry::Box p{9.0F, -3.0F, -1.0F, 0.6F, 0.6F, 1.7F, 0.0F};
  const auto ids = fill_box(f.points, p, 2);
  labels::FrameLabels fl;
  fl.frame_id = f.id;
  fl.boxes.push_back({0, io::ObjectClass::car, b});
  fl.clusters.push_back(labels::make_cluster(f.points, ids, io::ObjectClass::pedestrian, 1));
  const Sample s = make_sample(f, fl);
  EXPECT_EQ(s.frame_id, "000001");
  EXPECT_EQ(s.points.size(), f.points.size());
  ASSERT_EQ(s.boxes.size(), 1U);
  ASSERT_EQ(s.clusters.size(), 1U);
  EXPECT_EQ(s.clusters[0].centre.x, fl.clusters[0].centre.x);
  EXPECT_EQ(s.clusters[0].radius, fl.clusters[0].radius);
  // Recomputing gives the labels library's numbers exactly.
  Sample r = s;
  refresh_cluster_centres(r);
  EXPECT_EQ(r.clusters[0].centre.x, fl.clusters[0].centre.x);
  EXPECT_EQ(r.clusters[0].centre.y, fl.clusters[0].centre.y);
  EXPECT_EQ(r.clusters[0].radius, fl.clusters[0].radius);

  labels::FrameLabels other = fl;
  other.frame_id = "000002";
  EXPECT_THROW((void)make_sample(f, other), AssignError);
  labels::FrameLabels bad_id = fl;
  bad_id.clusters[0].point_ids.push_back(static_cast<std::uint32_t>(f.points.size()));
  EXPECT_THROW((void)make_sample(f, bad_id), AssignError);
  labels::FrameLabels bad_box = fl;
  bad_box.boxes[0].box.w = -1.0F;
  EXPECT_THROW((void)make_sample(f, bad_box), AssignError);
}

}  // namespace
}  // namespace mixsup::train
