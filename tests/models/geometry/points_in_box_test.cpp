#include "mixsup/geometry/points_in_box.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "random_boxes.hpp"

namespace mixsup::geometry {
namespace {

using testing::random_box;
using testing::random_point;
using testing::Rng;

// Brute force in double, through the box corners rather than a rotation into the box frame:
// a point is inside a convex counter-clockwise polygon when it is left of every edge.
bool brute_inside(const Point& p, const Box& b, Region region, float margin) {
  Box grown = b;
  grown.l += 2.0F * margin;
  grown.w += 2.0F * margin;
  const auto c = bev_corners(grown);
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec2& s = c[i];
    const Vec2& e = c[(i + 1) % 4];
    const double cross = (static_cast<double>(e.x) - s.x) * (static_cast<double>(p.y) - s.y) -
                         (static_cast<double>(e.y) - s.y) * (static_cast<double>(p.x) - s.x);
    if (cross < 0.0) {
      return false;
    }
  }
  return region == Region::bev || std::fabs(static_cast<double>(p.z) - b.z) <= 0.5 * b.h + margin;
}

// Distance of p from the boundary of b in BEV (in b's frame): points this close to an edge may
// fall either way by float rounding, so the comparisons skip them.
bool near_boundary(const Point& p, const Box& b, Region region, float margin) {
  const double c = std::cos(static_cast<double>(b.yaw));
  const double s = std::sin(static_cast<double>(b.yaw));
  const double dx = static_cast<double>(p.x) - b.x;
  const double dy = static_cast<double>(p.y) - b.y;
  const double u = std::fabs(c * dx + s * dy) - (0.5 * b.l + margin);
  const double v = std::fabs(c * dy - s * dx) - (0.5 * b.w + margin);
  const double z = std::fabs(static_cast<double>(p.z) - b.z) - (0.5 * b.h + margin);
  constexpr double eps = 1e-4;
  return std::fabs(u) < eps || std::fabs(v) < eps ||
         (region == Region::box3d && std::fabs(z) < eps);
}

TEST(PointsInBoxTest, SinglePointsHandWorked) {
  const Box b{10, 0, 0, 4, 2, 2, std::numbers::pi_v<float> / 2};  // length along y
  EXPECT_TRUE(point_in_box({10, 1.9F, 0, 0}, b, Region::bev));
  EXPECT_FALSE(point_in_box({11.1F, 0, 0, 0}, b, Region::bev));
  EXPECT_TRUE(point_in_box({11.1F, 0, 0, 0}, b, Region::bev, 0.2F));
  EXPECT_TRUE(point_in_box({10, 0, 5, 0}, b, Region::bev));
  EXPECT_FALSE(point_in_box({10, 0, 5, 0}, b, Region::box3d));
  EXPECT_TRUE(point_in_box({10, 0, 0.9F, 0}, b, Region::box3d));
  EXPECT_FALSE(point_in_box({10, 0, 1.1F, 0}, b, Region::box3d));
  EXPECT_TRUE(point_in_box({10, 0, 1.1F, 0}, b, Region::box3d, 0.2F));
  // Shrunk to 2.8 m along y and 0.8 m along x.
  EXPECT_TRUE(point_in_box({10, 1.3F, 0, 0}, b, Region::bev, -0.6F));
  EXPECT_FALSE(point_in_box({10.5F, 0, 0, 0}, b, Region::bev, -0.6F));
}

TEST(PointsInBoxTest, MaskMatchesBruteForceOnRandomData) {
  Rng rng(11);
  std::vector<Point> points;
  for (int i = 0; i < 20000; ++i) {
    points.push_back(random_point(rng, 8.0));
  }
  std::vector<std::uint8_t> mask(points.size());
  for (int t = 0; t < 40; ++t) {
    const Box b = random_box(rng, 5.0);
    const float margin = rng.uniformf(-0.2, 0.5);
    const Region region = t % 2 == 0 ? Region::bev : Region::box3d;
    std::size_t count = 0;
    ASSERT_EQ(points_in_box(points, b, region, margin, mask, &count), Status::ok);
    std::size_t want = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (near_boundary(points[i], b, region, margin)) {
        want += mask[i];
        continue;
      }
      const bool inside = brute_inside(points[i], b, region, margin);
      ASSERT_EQ(mask[i] != 0, inside) << "box " << t << " point " << i;
      want += inside ? 1 : 0;
    }
    EXPECT_EQ(count, want);
  }
}

TEST(PointsInBoxTest, AssignAndCountMatchBruteForceOnRandomData) {
  Rng rng(12);
  std::vector<Point> points;
  std::vector<Box> boxes;
  for (int i = 0; i < 30000; ++i) {
    points.push_back(random_point(rng, 15.0));
  }
  for (int j = 0; j < 60; ++j) {
    boxes.push_back(random_box(rng, 14.0));
  }
  for (const Region region : {Region::bev, Region::box3d}) {
    const float margin = 0.1F;
    std::vector<std::int32_t> owner(points.size(), 7);
    std::vector<std::int32_t> counts(boxes.size(), -1);
    ASSERT_EQ(assign_points_to_boxes(points, boxes, region, margin, owner), Status::ok);
    ASSERT_EQ(count_points_in_boxes(points, boxes, region, margin, counts), Status::ok);
    // Points within rounding distance of a box's boundary may count either way.
    std::vector<std::int32_t> sure(boxes.size(), 0);
    std::vector<std::int32_t> unsure(boxes.size(), 0);
    std::size_t assigned = 0;
    std::size_t shared = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::int32_t first = -1;
      bool ambiguous = false;
      int holders = 0;
      for (std::size_t j = 0; j < boxes.size(); ++j) {
        const bool edge = near_boundary(points[i], boxes[j], region, margin);
        ambiguous = ambiguous || edge;
        unsure[j] += edge ? 1 : 0;
        if (brute_inside(points[i], boxes[j], region, margin)) {
          sure[j] += edge ? 0 : 1;
          ++holders;
          first = first < 0 ? static_cast<std::int32_t>(j) : first;
        }
      }
      if (!ambiguous) {
        ASSERT_EQ(owner[i], first) << "point " << i;
      }
      assigned += first >= 0 ? 1 : 0;
      shared += holders > 1 ? 1 : 0;
    }
    for (std::size_t j = 0; j < boxes.size(); ++j) {
      EXPECT_GE(counts[j], sure[j]) << "box " << j;
      EXPECT_LE(counts[j], sure[j] + unsure[j]) << "box " << j;
    }
    EXPECT_GT(assigned, 1000U);
    EXPECT_GT(shared, 10U) << "overlapping boxes should test first-box-wins";
  }
}

TEST(PointsInBoxTest, ReportsShortOutputs) {
  const Point points[] = {{0, 0, 0, 0}, {1, 1, 1, 0}};
  const Box boxes[] = {{0, 0, 0, 1, 1, 1, 0}};
  std::uint8_t mask[1];
  std::int32_t owner[1];
  EXPECT_EQ(points_in_box(points, boxes[0], Region::bev, 0.0F, mask), Status::output_too_small);
  EXPECT_EQ(assign_points_to_boxes(points, boxes, Region::bev, 0.0F, owner),
            Status::output_too_small);
  EXPECT_EQ(count_points_in_boxes(points, boxes, Region::bev, 0.0F, {}), Status::output_too_small);
  std::int32_t none_owner[2] = {5, 5};
  EXPECT_EQ(assign_points_to_boxes(points, {}, Region::bev, 0.0F, none_owner), Status::ok);
  EXPECT_EQ(none_owner[0], -1);
  EXPECT_EQ(none_owner[1], -1);
}

}  // namespace
}  // namespace mixsup::geometry
