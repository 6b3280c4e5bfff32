#include "mixsup/geometry/box.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

namespace mixsup::geometry {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

TEST(BoxTest, BevCornersAreCounterClockwiseAndStartFrontLeft) {
  const Box b{1.0F, 2.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.0F};
  const auto c = bev_corners(b);
  EXPECT_FLOAT_EQ(c[0].x, 3.0F);
  EXPECT_FLOAT_EQ(c[0].y, 3.0F);
  EXPECT_FLOAT_EQ(c[1].x, -1.0F);
  EXPECT_FLOAT_EQ(c[1].y, 3.0F);
  EXPECT_FLOAT_EQ(c[2].x, -1.0F);
  EXPECT_FLOAT_EQ(c[2].y, 1.0F);
  EXPECT_FLOAT_EQ(c[3].x, 3.0F);
  EXPECT_FLOAT_EQ(c[3].y, 1.0F);
  double twice_area = 0.0;
  for (std::size_t i = 0, j = 3; i < 4; j = i++) {
    twice_area += static_cast<double>(c[j].x) * c[i].y - static_cast<double>(c[i].x) * c[j].y;
  }
  EXPECT_NEAR(twice_area, 2.0 * 8.0, 1e-5);  // positive: counter-clockwise
}

TEST(BoxTest, YawTurnsLengthCounterClockwiseFromX) {
  // Heading +y: the front corners lie at larger y.
  const Box b{0.0F, 0.0F, 0.0F, 4.0F, 2.0F, 1.0F, kPi / 2.0F};
  const auto c = bev_corners(b);
  EXPECT_NEAR(c[0].x, -1.0F, 1e-6);
  EXPECT_NEAR(c[0].y, 2.0F, 1e-6);
  EXPECT_NEAR(c[3].x, 1.0F, 1e-6);
  EXPECT_NEAR(c[3].y, 2.0F, 1e-6);
}

TEST(BoxTest, Corners3dSpanTheHeightAroundTheCentre) {
  const Box b{0.0F, 0.0F, 1.0F, 4.0F, 2.0F, 3.0F, 0.3F};
  const auto c = corners_3d(b);
  const auto bev = bev_corners(b);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_FLOAT_EQ(c[i].z, -0.5F);
    EXPECT_FLOAT_EQ(c[i + 4].z, 2.5F);
    EXPECT_FLOAT_EQ(c[i].x, bev[i].x);
    EXPECT_FLOAT_EQ(c[i + 4].y, bev[i].y);
  }
}

TEST(BoxTest, NormalizeYawLandsInHalfOpenInterval) {
  EXPECT_FLOAT_EQ(normalize_yaw(0.25F), 0.25F);
  EXPECT_FLOAT_EQ(normalize_yaw(kPi), kPi);
  EXPECT_NEAR(normalize_yaw(-kPi), kPi, 1e-6F);  // -pi_f is out of range: it wraps
  EXPECT_NEAR(normalize_yaw(3.0F * kPi), kPi, 1e-5);
  EXPECT_NEAR(normalize_yaw(-0.5F * kPi - 4.0F * kPi), -0.5F * kPi, 1e-5);
  for (float y = -40.0F; y < 40.0F; y += 0.37F) {
    const float n = normalize_yaw(y);
    EXPECT_GT(n, -kPi) << y;
    EXPECT_LE(n, kPi) << y;
    EXPECT_NEAR(std::cos(n), std::cos(y), 1e-4) << y;
    EXPECT_NEAR(std::sin(n), std::sin(y), 1e-4) << y;
  }
}

TEST(BoxTest, CheckFindsNonFiniteAndNonPositiveSizes) {
  const Box good{0.0F, 0.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.1F};
  EXPECT_EQ(check_box(good), BoxError::none);
  Box b = good;
  b.w = 0.0F;
  EXPECT_EQ(check_box(b), BoxError::non_positive_size);
  b = good;
  b.h = -1.0F;
  EXPECT_EQ(check_box(b), BoxError::non_positive_size);
  b = good;
  b.yaw = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(check_box(b), BoxError::non_finite);
  b = good;
  b.l = std::numeric_limits<float>::quiet_NaN();  // NaN size: non-finite, not "positive"
  EXPECT_EQ(check_box(b), BoxError::non_finite);
  b = good;
  b.x = std::numeric_limits<float>::infinity();
  EXPECT_EQ(check_box(b), BoxError::non_finite);
}

TEST(BoxTest, CheckBoxesNamesTheFirstBadBox) {
  const Box good{0.0F, 0.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.1F};
  Box bad = good;
  bad.l = -2.0F;
  const Box boxes[] = {good, good, bad, good};
  const BoxCheck check = check_boxes(boxes);
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(check.error, BoxError::non_positive_size);
  EXPECT_EQ(check.index, 2U);
  EXPECT_EQ(describe(check.error), "box has a length, width or height <= 0");
  EXPECT_TRUE(check_boxes(std::span<const Box>(boxes, 2)).ok());
  EXPECT_TRUE(check_boxes({}).ok());
}

}  // namespace
}  // namespace mixsup::geometry
