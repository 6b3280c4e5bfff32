#include "mixsup/labels/cluster.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "mixsup/labels/error.hpp"

#include "frames.hpp"

namespace mixsup::labels {
namespace {

using testing::point;

TEST(ClusterTest, CentreIsTheMidpointOfTheExtentsAndRadiusAddsAQuarterMetre) {
  const std::vector<geometry::Point> pts = {
      point(1.0F, 2.0F, -1.0F),  // 0
      point(3.0F, 2.5F, 0.0F),   // 1
      point(2.0F, 6.0F, 1.0F),   // 2
      point(9.0F, 9.0F, 9.0F),   // 3, not in the cluster
      point(1.5F, 3.0F, -0.5F),  // 4
  };
  const ClusterLabel c = make_cluster(pts, {4, 2, 0, 1, 2}, io::ObjectClass::pedestrian, 7);
  EXPECT_EQ(c.object, 7U);
  EXPECT_EQ(c.cls, io::ObjectClass::pedestrian);
  EXPECT_EQ(c.point_ids, (std::vector<std::uint32_t>{0, 1, 2, 4}));  // sorted, duplicate gone
  EXPECT_EQ(c.size(), 4U);
  // x in [1, 3] -> 2; y in [2, 6] -> 4; z in [-1, 1] -> 0. Not the mean (x mean 1.875).
  EXPECT_FLOAT_EQ(c.centre.x, 2.0F);
  EXPECT_FLOAT_EQ(c.centre.y, 4.0F);
  EXPECT_FLOAT_EQ(c.centre.z, 0.0F);
  // BEV distances from (2, 4): sqrt(1 + 4), sqrt(1 + 2.25), 2, sqrt(0.25 + 1): the first wins.
  EXPECT_NEAR(c.radius, std::sqrt(5.0) + 0.25, 1e-6);
}

TEST(ClusterTest, RadiusIgnoresHeight) {
  const std::vector<geometry::Point> pts = {point(0.0F, 0.0F, -50.0F), point(0.0F, 0.0F, 50.0F)};
  const ClusterLabel c = make_cluster(pts, {0, 1}, io::ObjectClass::car, 0);
  EXPECT_FLOAT_EQ(c.radius, kClusterRadiusMargin);
  EXPECT_FLOAT_EQ(c.centre.z, 0.0F);
}

TEST(ClusterTest, RefusesEmptyAndOutOfRange) {
  const std::vector<geometry::Point> pts = {point(0.0F, 0.0F, 0.0F)};
  EXPECT_THROW((void)make_cluster(pts, {}, io::ObjectClass::car, 0), LabelError);
  EXPECT_THROW((void)make_cluster(pts, {0, 1}, io::ObjectClass::car, 0), LabelError);
}

TEST(ClusterTest, PointIdsInBox) {
  std::vector<geometry::Point> pts;
  for (int i = 0; i < 10; ++i) {
    pts.push_back(point(static_cast<float>(i), 0.0F, static_cast<float>(i % 2) * 5.0F));
  }
  const geometry::Box b{4.5F, 0.0F, 0.0F, 5.0F, 1.0F, 2.0F, 0.0F};  // x in [2, 7]
  EXPECT_EQ(point_ids_in_box(pts, b, geometry::Region::bev),
            (std::vector<std::uint32_t>{2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(point_ids_in_box(pts, b, geometry::Region::box3d),
            (std::vector<std::uint32_t>{2, 4, 6}));  // odd ones sit at z = 5
}

}  // namespace
}  // namespace mixsup::labels
