#include "mixsup/kitti/image.hpp"

#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "kitti_test_support.hpp"

namespace mixsup::kitti {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(ProjectBoxTest, HandCheckedCubeStraightAhead) {
  // A 2 m cube 10 m ahead: its faces lie at depths 9 and 11 m and +-1 m sideways and up, so
  // the nearest face spans 600 +- 700 / 9 px across and 180 +- 700 / 9 px down.
  const ImageBox ib =
      project_box({10.0F, 0.0F, 0.0F, 2.0F, 2.0F, 2.0F, 0.0F}, testing::simple_calib());
  ASSERT_TRUE(ib.visible);
  EXPECT_NEAR(ib.bbox2d[0], 600.0 - 700.0 / 9.0, 1e-3);
  EXPECT_NEAR(ib.bbox2d[1], 180.0 - 700.0 / 9.0, 1e-3);
  EXPECT_NEAR(ib.bbox2d[2], 600.0 + 700.0 / 9.0, 1e-3);
  EXPECT_NEAR(ib.bbox2d[3], 180.0 + 700.0 / 9.0, 1e-3);
  EXPECT_EQ(ib.truncation, 0.0F);
}

TEST(ProjectBoxTest, BoxAcrossTheLeftImageEdgeIsClippedAndTruncated) {
  // Camera x from -9.571 to -7.571 m: u from 600 - 700 * 9.571 / 9 (< 0) to
  // 600 - 700 * 7.571 / 11 (> 0).
  const float y = 8.571F;
  const ImageBox ib =
      project_box({10.0F, y, 0.0F, 2.0F, 2.0F, 2.0F, 0.0F}, testing::simple_calib());
  ASSERT_TRUE(ib.visible);
  const double u_min = 600.0 - 700.0 * (y + 1.0) / 9.0;
  const double u_max = 600.0 - 700.0 * (y - 1.0) / 11.0;
  ASSERT_LT(u_min, 0.0);
  EXPECT_EQ(ib.bbox2d[0], 0.0F);
  EXPECT_NEAR(ib.bbox2d[2], u_max, 1e-3);
  EXPECT_NEAR(ib.truncation, 1.0 - u_max / (u_max - u_min), 1e-5);
}

TEST(ProjectBoxTest, BoxesBehindOrBesideTheCameraAreNotVisible) {
  const io::Calib c = testing::simple_calib();
  const ImageBox behind = project_box({-10.0F, 0.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.0F}, c);
  EXPECT_FALSE(behind.visible);
  EXPECT_EQ(behind.truncation, 1.0F);
  EXPECT_EQ(behind.bbox2d[2], 0.0F);
  const ImageBox beside = project_box({5.0F, 30.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.0F}, c);
  EXPECT_FALSE(beside.visible);
}

TEST(ProjectBoxTest, BoxThroughTheCameraPlaneIsCutThere) {
  // Half of a 4 m box lies behind the camera: its near part fills the image and beyond.
  const ImageBox ib =
      project_box({0.5F, 0.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.0F}, testing::simple_calib());
  ASSERT_TRUE(ib.visible);
  EXPECT_EQ(ib.bbox2d[0], 0.0F);
  EXPECT_EQ(ib.bbox2d[2], 1241.0F);
  EXPECT_EQ(ib.bbox2d[3], 374.0F);
  EXPECT_GT(ib.truncation, 0.9F);
}

TEST(ObservationAngleTest, HandCheckedAngles) {
  const io::Calib c = testing::simple_calib();
  // Straight ahead, heading forward: rotation_y = -pi/2 and the ray is along +z.
  EXPECT_NEAR(observation_angle({10.0F, 0.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.0F}, c), -kPi / 2, 1e-6);
  // 45 degrees to the right: the ray angle atan2(x, z) = pi/4 comes off.
  EXPECT_NEAR(observation_angle({10.0F, -10.0F, 0.0F, 4.0F, 2.0F, 1.5F, 0.0F}, c), -3 * kPi / 4,
              1e-6);
  // Heading left (yaw pi/2, rotation_y pi) at 45 degrees left: pi + pi/4 wraps to -3pi/4.
  EXPECT_NEAR(
      observation_angle({10.0F, 10.0F, 0.0F, 4.0F, 2.0F, 1.5F, static_cast<float>(kPi / 2)}, c),
      -3 * kPi / 4, 1e-6);
}

TEST(FillImageFieldsTest, FillsEveryObjectButDontCare) {
  io::Frame f;
  f.id = "000007";
  io::Object car;
  car.box = {10.0F, 0.0F, 0.0F, 2.0F, 2.0F, 2.0F, 0.0F};
  car.occlusion = 2;
  io::Object dc;
  dc.type = io::ObjectType::dont_care;
  dc.bbox2d = {1, 2, 3, 4};
  dc.alpha = -10.0F;
  f.objects = {car, dc};
  EXPECT_THROW(fill_image_fields(f), std::invalid_argument);
  f.calib = testing::simple_calib();
  fill_image_fields(f, 1242, 375);
  EXPECT_NEAR(f.objects[0].bbox2d[0], 600.0 - 700.0 / 9.0, 1e-3);
  EXPECT_NEAR(f.objects[0].alpha, -kPi / 2, 1e-6);
  EXPECT_EQ(f.objects[0].truncation, 0.0F);
  EXPECT_EQ(f.objects[0].occlusion, 2);  // not an image field
  EXPECT_EQ(f.objects[1].bbox2d[3], 4.0F);
  EXPECT_EQ(f.objects[1].alpha, -10.0F);
  // A smaller image clips the same box.
  fill_image_fields(f, 640, 200);
  EXPECT_EQ(f.objects[0].bbox2d[3], 199.0F);
  EXPECT_GT(f.objects[0].truncation, 0.0F);
}

}  // namespace
}  // namespace mixsup::kitti
