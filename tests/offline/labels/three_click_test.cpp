#include "mixsup/labels/three_click.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/truth.hpp"

#include "frames.hpp"

namespace mixsup::labels {
namespace {

using testing::point;

TEST(ParallelogramTest, RectangleFromThreeCorners) {
  // p1 = (0, 0) shared; p0 = (4, 0), p2 = (0, 2): the rectangle [0, 4] x [0, 2].
  const ThreeClicks c{{4.0F, 0.0F}, {0.0F, 0.0F}, {0.0F, 2.0F}};
  EXPECT_TRUE(in_parallelogram(c, 2.0F, 1.0F));
  EXPECT_TRUE(in_parallelogram(c, 0.0F, 0.0F));  // closed: corners and edges are inside
  EXPECT_TRUE(in_parallelogram(c, 4.0F, 2.0F));  // the fourth corner, never clicked
  EXPECT_TRUE(in_parallelogram(c, 4.0F, 1.0F));
  EXPECT_FALSE(in_parallelogram(c, 4.01F, 1.0F));
  EXPECT_FALSE(in_parallelogram(c, 2.0F, -0.01F));
  EXPECT_FALSE(in_parallelogram(c, 2.0F, 2.01F));
  EXPECT_FALSE(in_parallelogram(c, -1.0F, 1.0F));
  // The triangle p0 p1 p2 is not the region: (3.5, 1.5) lies beyond its hypotenuse.
  EXPECT_TRUE(in_parallelogram(c, 3.5F, 1.5F));
}

TEST(ParallelogramTest, AnyHeightAndEitherClickOrder) {
  std::vector<geometry::Point> pts = {point(1.0F, 1.0F, -100.0F), point(1.0F, 1.0F, 100.0F),
                                      point(2.0F, 0.5F, 0.0F), point(5.0F, 1.0F, 0.0F),
                                      point(1.0F, 3.0F, 0.0F)};
  const ThreeClicks ccw{{4.0F, 0.0F}, {0.0F, 0.0F}, {0.0F, 2.0F}};
  const ThreeClicks cw{{0.0F, 2.0F}, {0.0F, 0.0F}, {4.0F, 0.0F}};
  // The same rectangle clicked from the opposite corner.
  const ThreeClicks far{{0.0F, 2.0F}, {4.0F, 2.0F}, {4.0F, 0.0F}};
  const std::vector<std::uint32_t> want{0, 1, 2};
  EXPECT_EQ(points_in_parallelogram(pts, ccw), want);
  EXPECT_EQ(points_in_parallelogram(pts, cw), want);
  EXPECT_EQ(points_in_parallelogram(pts, far), want);
}

TEST(ParallelogramTest, SkewedAndRotated) {
  // Edges (3, 0) and (1, 2) from p1 = (1, 1): a slanted parallelogram.
  const ThreeClicks c{{4.0F, 1.0F}, {1.0F, 1.0F}, {2.0F, 3.0F}};
  EXPECT_TRUE(in_parallelogram(c, 4.4F, 2.0F));   // right of p0, inside the slant
  EXPECT_FALSE(in_parallelogram(c, 1.2F, 2.0F));  // inside the bounding box, left of the slant
  EXPECT_TRUE(in_parallelogram(c, 4.9F, 2.9F));   // near the unclicked corner (5, 3)
  EXPECT_FALSE(in_parallelogram(c, 5.2F, 3.0F));
  // A rotated rectangle: the BEV footprint of a box, clicked at three of its corners.
  const geometry::Box b{10.0F, -3.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.7F};
  const auto k = geometry::bev_corners(b);
  const ThreeClicks r{k[0], k[1], k[2]};
  EXPECT_TRUE(in_parallelogram(r, b.x, b.y));
  const float c7 = std::cos(0.7F);
  const float s7 = std::sin(0.7F);
  EXPECT_TRUE(in_parallelogram(r, b.x + 1.9F * c7, b.y + 1.9F * s7));   // along l, inside
  EXPECT_FALSE(in_parallelogram(r, b.x + 2.1F * c7, b.y + 2.1F * s7));  // along l, outside
  EXPECT_FALSE(in_parallelogram(r, b.x - 1.1F * s7, b.y + 1.1F * c7));  // across w, outside
}

TEST(ParallelogramTest, CollinearClicksHoldNothing) {
  const ThreeClicks c{{4.0F, 0.0F}, {0.0F, 0.0F}, {2.0F, 0.0F}};
  EXPECT_FALSE(in_parallelogram(c, 1.0F, 0.0F));
  const std::vector<geometry::Point> pts = {point(1.0F, 0.0F, 0.0F)};
  EXPECT_TRUE(points_in_parallelogram(pts, c).empty());
}

TEST(SimulatedAnnotatorTest, NoiselessClicksTraceTheBox) {
  const geometry::Box b{3.0F, 4.0F, 0.8F, 3.9F, 1.6F, 1.56F, -2.2F};
  const auto corners = geometry::bev_corners(b);
  Rng rng(12);
  for (int i = 0; i < 20; ++i) {
    const ThreeClicks c = simulate_clicks(b, {0.0F, 0.0F}, rng);
    // p1 is a corner and p0, p2 its two neighbours, so the region is the box footprint.
    const auto is_corner = [&](geometry::Vec2 p) {
      return std::any_of(corners.begin(), corners.end(), [&](geometry::Vec2 q) {
        return std::hypot(p.x - q.x, p.y - q.y) < 1e-4F;
      });
    };
    EXPECT_TRUE(is_corner(c.p0) && is_corner(c.p1) && is_corner(c.p2));
    const double e0 = std::hypot(c.p0.x - c.p1.x, c.p0.y - c.p1.y);
    const double e2 = std::hypot(c.p2.x - c.p1.x, c.p2.y - c.p1.y);
    EXPECT_NEAR(std::min(e0, e2), 1.6, 1e-4);
    EXPECT_NEAR(std::max(e0, e2), 3.9, 1e-4);
  }
}

TEST(SimulatedAnnotatorTest, MarginAndNoise) {
  const geometry::Box b{0.0F, 0.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.0F};
  Rng rng(3);
  double sum_dx = 0.0;
  double sum_dx2 = 0.0;
  constexpr int kClickDraws = 4000;
  for (int i = 0; i < kClickDraws; ++i) {
    const ThreeClicks c = simulate_clicks(b, {0.2F, 0.05F}, rng);
    // Corners aimed at (+-2.2, +-1.2); the error is the distance from the nearest aim.
    const double dx = std::fabs(c.p1.x) - 2.2;
    sum_dx += dx;
    sum_dx2 += dx * dx;
  }
  EXPECT_NEAR(sum_dx / kClickDraws, 0.0, 0.005);
  EXPECT_NEAR(std::sqrt(sum_dx2 / kClickDraws), 0.05, 0.005);
  Rng a(7);
  Rng b2(7);
  const ThreeClicks x = simulate_clicks(b, {}, a);
  const ThreeClicks y = simulate_clicks(b, {}, b2);
  EXPECT_TRUE(x.p0.x == y.p0.x && x.p1.y == y.p1.y && x.p2.x == y.p2.x);
}

TEST(SimulatedAnnotatorTest, ClickLabelSets) {
  io::Frame f;
  f.id = "clicks";
  testing::add_object(f, io::ObjectType::car, {0.0F, 0.0F, 0.8F, 4.0F, 1.8F, 1.5F, 0.4F}, 10);
  testing::add_object(f, io::ObjectType::pedestrian, {6.0F, 2.0F, 0.9F, 0.8F, 0.6F, 1.7F, 0.0F}, 6);
  std::vector<io::Frame> frames{f};
  LabelConfig cfg;
  cfg.mode = BudgetMode::all_clusters;
  cfg.noise = ClusterNoise::clicks;
  cfg.clicks = {0.0F, 0.0F};
  const LabelSet exact = make_label_set(frames, cfg);
  EXPECT_DOUBLE_EQ(noise_miou(frames, exact).mean_iou, 1.0);
  // Clicks take every height: ground under the car joins its cluster.
  testing::add_ground(frames[0], -3.0F, 3.0F, -3.0F, 3.0F, 0.2F, 0.0F);
  cfg.clicks = {0.1F, 0.05F};
  const NoiseReport r = noise_miou(frames, make_label_set(frames, cfg));
  EXPECT_LT(r.class_mean_iou[0], 0.95);
  EXPECT_GT(r.class_mean_iou[0], 0.5);
  EXPECT_EQ(r.clusters, 2U);
}

}  // namespace
}  // namespace mixsup::labels
