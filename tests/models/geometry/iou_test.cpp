#include "mixsup/geometry/iou.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "random_boxes.hpp"

namespace mixsup::geometry {
namespace {

using testing::nearby_box;
using testing::random_box;
using testing::Rng;

constexpr float kPiF = std::numbers::pi_v<float>;

Box make(float x, float y, float l, float w, float yaw, float z = 0.0F, float h = 1.0F) {
  return Box{x, y, z, l, w, h, yaw};
}

// Rotates b about the origin by angle and then moves it by (tx, ty, tz).
Box moved(const Box& b, float angle, float tx, float ty, float tz) {
  const float c = std::cos(angle);
  const float s = std::sin(angle);
  Box r = b;
  r.x = c * b.x - s * b.y + tx;
  r.y = s * b.x + c * b.y + ty;
  r.z = b.z + tz;
  r.yaw = b.yaw + angle;
  return r;
}

TEST(IouTest, BoxWithItselfIsOne) {
  Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const Box b = random_box(rng);
    EXPECT_NEAR(iou_bev(b, b), 1.0F, 1e-6F);
    EXPECT_NEAR(iou_3d(b, b), 1.0F, 1e-6F);
    EXPECT_NEAR(iou_bev_nearest(b, b), 1.0F, 1e-6F);
  }
}

TEST(IouTest, SymmetricAndInUnitInterval) {
  Rng rng(2);
  int overlapping = 0;
  for (int i = 0; i < 2000; ++i) {
    const Box a = random_box(rng);
    const Box b = nearby_box(rng, a);
    const float ab = iou_bev(a, b);
    EXPECT_NEAR(ab, iou_bev(b, a), 1e-6F);
    EXPECT_NEAR(iou_3d(a, b), iou_3d(b, a), 1e-6F);
    EXPECT_NEAR(iou_bev_nearest(a, b), iou_bev_nearest(b, a), 1e-6F);
    for (const float v : {ab, iou_3d(a, b), iou_bev_nearest(a, b)}) {
      EXPECT_GE(v, 0.0F);
      EXPECT_LE(v, 1.0F);
    }
    EXPECT_LE(iou_3d(a, b), ab + 1e-6F) << "3D overlap needs BEV overlap";
    overlapping += ab > 0.0F;
  }
  EXPECT_GT(overlapping, 500) << "the random pairs should exercise real intersections";
}

TEST(IouTest, UnchangedWhenBothBoxesMoveAndRotateTogether) {
  Rng rng(3);
  for (int i = 0; i < 500; ++i) {
    const Box a = random_box(rng, 10.0);
    const Box b = nearby_box(rng, a);
    const float angle = rng.uniformf(-4.0, 4.0);
    const float tx = rng.uniformf(-60.0, 60.0);
    const float ty = rng.uniformf(-60.0, 60.0);
    const float tz = rng.uniformf(-2.0, 2.0);
    EXPECT_NEAR(iou_bev(moved(a, angle, tx, ty, tz), moved(b, angle, tx, ty, tz)), iou_bev(a, b),
                2e-5F);
    EXPECT_NEAR(iou_3d(moved(a, angle, tx, ty, tz), moved(b, angle, tx, ty, tz)), iou_3d(a, b),
                2e-5F);
  }
}

TEST(IouTest, SeparatedBoxesGiveZero) {
  EXPECT_EQ(iou_bev(make(0, 0, 2, 2, 0), make(5, 0, 2, 2, 0)), 0.0F);
  EXPECT_EQ(iou_bev(make(0, 0, 4, 1, 0.7F), make(0, 3, 4, 1, 0.7F)), 0.0F);
  EXPECT_EQ(iou_3d(make(0, 0, 2, 2, 0), make(5, 0, 2, 2, 0)), 0.0F);
  // Same footprint, stacked without height overlap.
  EXPECT_EQ(iou_3d(make(0, 0, 2, 2, 0, 0.0F, 1.0F), make(0, 0, 2, 2, 0, 2.0F, 1.0F)), 0.0F);
  EXPECT_EQ(iou_bev_nearest(make(0, 0, 2, 2, 0), make(5, 0, 2, 2, 0)), 0.0F);
}

TEST(IouTest, ExactlyTouchingBoxesGiveZero) {
  EXPECT_EQ(iou_bev(make(0, 0, 2, 2, 0), make(2, 0, 2, 2, 0)), 0.0F);  // edge
  EXPECT_EQ(iou_bev(make(0, 0, 2, 2, 0), make(2, 2, 2, 2, 0)), 0.0F);  // corner
  // l along y; cos(float(pi / 2)) is not 0, so allow for a rounding sliver.
  EXPECT_NEAR(iou_bev(make(0, 0, 4, 2, kPiF / 2), make(2, 0, 2, 2, 0)), 0.0F, 1e-6F);
  EXPECT_EQ(iou_3d(make(0, 0, 2, 2, 0, 0.0F), make(0, 0, 2, 2, 0, 1.0F)), 0.0F);  // faces in z
  EXPECT_EQ(iou_bev_nearest(make(0, 0, 2, 2, 0), make(2, 0, 2, 2, 0)), 0.0F);
  // Rotated: two diamonds sharing an edge. Float corners leave a sliver of rounding at most.
  const float d = std::sqrt(2.0F);
  EXPECT_NEAR(iou_bev(make(0, 0, 2, 2, kPiF / 4), make(d, d, 2, 2, kPiF / 4)), 0.0F, 1e-6F);
}

TEST(IouTest, ContainedBoxGivesAreaRatio) {
  const Box big = make(1, 1, 6, 4, 0.4F, 0.0F, 4.0F);
  const Box small = make(1.2F, 0.9F, 2, 1, 0.4F, 0.5F, 1.0F);
  EXPECT_NEAR(iou_bev(big, small), 2.0F / 24.0F, 1e-6F);
  EXPECT_NEAR(iou_3d(big, small), 2.0F / 96.0F, 1e-6F);
  EXPECT_NEAR(bev_intersection_area(big, small), 2.0, 1e-5);
}

TEST(IouTest, SameCentreRotatedByNinetyDegrees) {
  // A 4 x 2 box and its 90-degree turn share a 2 x 2 square: 4 / (8 + 8 - 4).
  const Box a = make(3, -2, 4, 2, 0.3F);
  Box b = a;
  b.yaw += kPiF / 2;
  EXPECT_NEAR(iou_bev(a, b), 1.0F / 3.0F, 1e-6F);
  EXPECT_NEAR(iou_3d(a, b), 1.0F / 3.0F, 1e-6F);
  // A square turned by 45 degrees: an octagon of area 8 (sqrt 2 - 1) for side 2.
  const Box s = make(0, 0, 2, 2, 0);
  const Box t = make(0, 0, 2, 2, kPiF / 4);
  const double octagon = 8.0 * (std::sqrt(2.0) - 1.0);
  EXPECT_NEAR(iou_bev(s, t), octagon / (8.0 - octagon), 1e-6);
}

TEST(IouTest, PartialOverlapHandWorked) {
  // Shift by half a length: intersection 2 x 2 = 4, union 8 + 8 - 4.
  EXPECT_NEAR(iou_bev(make(0, 0, 4, 2, 0), make(2, 0, 4, 2, 0)), 4.0F / 12.0F, 1e-6F);
  // Same footprint, half the height overlapping: 4 / (8 + 8 - 4) in volume.
  EXPECT_NEAR(iou_3d(make(0, 0, 2, 2, 0, 0.0F, 2.0F), make(0, 0, 2, 2, 0, 1.0F, 2.0F)),
              4.0F / 12.0F, 1e-6F);
}

TEST(IouTest, NearestSnapsYawToTheCloserAxis) {
  const Box a = make(0, 0, 4, 2, 0);
  // 80 degrees snaps to 90: the box becomes 2 x 4 and meets a in a 2 x 2 square.
  EXPECT_NEAR(iou_bev_nearest(a, make(0, 0, 4, 2, 80.0F * kPiF / 180.0F)), 4.0F / 12.0F, 1e-6F);
  // 30 degrees snaps to 0, 170 degrees to 180 (= 0 for a rectangle), -100 to -90.
  EXPECT_NEAR(iou_bev_nearest(a, make(0, 0, 4, 2, 30.0F * kPiF / 180.0F)), 1.0F, 1e-6F);
  EXPECT_NEAR(iou_bev_nearest(a, make(0, 0, 4, 2, 170.0F * kPiF / 180.0F)), 1.0F, 1e-6F);
  EXPECT_NEAR(iou_bev_nearest(a, make(0, 0, 4, 2, -100.0F * kPiF / 180.0F)), 4.0F / 12.0F, 1e-6F);
  // Unlike the rotated IoU, which sees the true 30-degree turn.
  EXPECT_LT(iou_bev(a, make(0, 0, 4, 2, 30.0F * kPiF / 180.0F)), 0.9F);
}

TEST(IouTest, DegenerateBoxesGiveZeroNotNan) {
  const Box good = make(0, 0, 2, 2, 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const Box bad[] = {make(0, 0, 0, 2, 0),           make(0, 0, 2, -1, 0),
                     make(nan, 0, 2, 2, 0),         make(0, 0, 2, 2, nan),
                     make(0, 0, nan, 2, 0),         make(inf, 0, 2, 2, 0),
                     make(0, 0, inf, 2, 0),         make(0, 0, 2, 2, 0, 0.0F, 0.0F),
                     make(0, 0, 2, 2, 0, nan, 1.0F)};
  for (const Box& b : bad) {
    for (const float v : {iou_bev(good, b), iou_bev(b, good), iou_3d(good, b), iou_3d(b, b),
                          iou_bev_nearest(good, b), iou_bev_nearest(b, good)}) {
      EXPECT_FALSE(std::isnan(v));
      EXPECT_GE(v, 0.0F);
      EXPECT_LE(v, 1.0F);
    }
    EXPECT_FALSE(check_box(b) == BoxError::none);
  }
}

TEST(IouTest, MatricesMatchPairwiseCalls) {
  Rng rng(4);
  std::vector<Box> a;
  std::vector<Box> b;
  for (int i = 0; i < 17; ++i) {
    a.push_back(random_box(rng, 6.0));
  }
  for (int i = 0; i < 23; ++i) {
    b.push_back(random_box(rng, 6.0));
  }
  std::vector<float> bev(a.size() * b.size(), -1.0F);
  std::vector<float> three(bev.size(), -1.0F);
  std::vector<float> nearest(bev.size(), -1.0F);
  ASSERT_EQ(iou_bev_matrix(a, b, bev), Status::ok);
  ASSERT_EQ(iou_3d_matrix(a, b, three), Status::ok);
  ASSERT_EQ(iou_bev_nearest_matrix(a, b, nearest), Status::ok);
  int nonzero = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      EXPECT_EQ(bev[i * b.size() + j], iou_bev(a[i], b[j]));
      EXPECT_EQ(three[i * b.size() + j], iou_3d(a[i], b[j]));
      EXPECT_EQ(nearest[i * b.size() + j], iou_bev_nearest(a[i], b[j]));
      nonzero += bev[i * b.size() + j] > 0.0F;
    }
  }
  EXPECT_GT(nonzero, 10);
  std::vector<float> small(a.size() * b.size() - 1);
  EXPECT_EQ(iou_bev_matrix(a, b, small), Status::output_too_small);
  EXPECT_EQ(iou_3d_matrix(a, b, small), Status::output_too_small);
  EXPECT_EQ(iou_bev_nearest_matrix(a, b, small), Status::output_too_small);
  EXPECT_EQ(iou_bev_matrix({}, b, {}), Status::ok);
}

}  // namespace
}  // namespace mixsup::geometry
