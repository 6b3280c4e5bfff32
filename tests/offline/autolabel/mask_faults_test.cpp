#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "mixsup/sim/camera.hpp"
#include "mixsup/sim/sensor.hpp"

namespace mixsup::sim {
namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// Two cars, one behind the other, and a bin, 12-25 m ahead of the camera.
Scene street() {
  Scene s;
  const Primitive body[] = {
      make_box(at(12.0, 0.0, 0.7), {3.9, 1.6, 1.0}, {0.5F, 0.0F}, io::PointClass::car),
      make_box(at(12.0, 0.0, 1.45), {2.0, 1.4, 0.5}, {0.5F, 0.0F}, io::PointClass::car)};
  add_object(s, io::ObjectType::car, body, 0.0);
  const Primitive far[] = {
      make_box(at(25.0, 1.5, 0.75), {3.9, 1.6, 1.5}, {0.5F, 0.0F}, io::PointClass::car)};
  add_object(s, io::ObjectType::car, far, 0.0);
  s.primitives.push_back(
      make_box(at(10.0, -4.0, 0.6), {1.0, 1.0, 1.2}, {0.5F, 0.0F}, io::PointClass::clutter));
  return s;
}

TEST(CameraTest, TheCameraSeesTheNearCarInFrontOfTheFarOne) {
  const Scene s = street();
  const CameraMaps m = render_camera(s, synthetic_calib(), 1.73F);
  std::size_t near = 0;
  std::size_t far = 0;
  for (const std::int32_t id : m.instance) {
    near += id == s.objects[0].instance_id ? 1 : 0;
    far += id == s.objects[1].instance_id ? 1 : 0;
  }
  EXPECT_GT(near, far);
  EXPECT_GT(far, 0U);
}

TEST(MaskFaultsTest, SameSeedSameMasksOtherSeedOtherMasks) {
  const Scene s = street();
  const CameraMaps m = render_camera(s, synthetic_calib(), 1.73F);
  MaskFaults f;
  f.over_segment = 0.5;
  f.bleed = 0.5;
  f.false_mask = 0.5;
  f.confusion = 0.3;
  f.miss_small_pixels = 0;
  const SegmenterMasks a = segment(s, m, f, 7);
  const SegmenterMasks b = segment(s, m, f, 7);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.cls, b.cls);
  bool differs = false;
  for (std::uint64_t seed = 8; seed < 20 && !differs; ++seed) {
    const SegmenterMasks c = segment(s, m, f, seed);
    differs = c.mask != a.mask || c.cls != a.cls;
  }
  EXPECT_TRUE(differs);
  // The calibration error too is a function of its seed.
  const CalibError e{10.0, 0.5};
  EXPECT_EQ(draw_calib_error(e, 3), draw_calib_error(e, 3));
  EXPECT_NE(draw_calib_error(e, 3), draw_calib_error(e, 4));
  const Eigen::Matrix4d err = draw_calib_error(e, 3);
  EXPECT_LE(err.col(3).head(3).cwiseAbs().maxCoeff(), 0.1);
}

TEST(MaskFaultsTest, WithoutFaultsEachObjectIsOneMaskOfItsClass) {
  const Scene s = street();
  const CameraMaps m = render_camera(s, synthetic_calib(), 1.73F);
  const SegmenterMasks a = segment(s, m, no_mask_faults(), 1);
  for (std::size_t p = 0; p < m.instance.size(); ++p) {
    EXPECT_EQ(a.mask[p] != 0, m.instance[p] >= 0);
    EXPECT_EQ(a.cls[p], m.instance[p] >= 0 ? 0 : -1);
  }
  MaskFaults f = no_mask_faults();
  f.over_segment = 1.0;  // both cars split (each has parts) ... the far one has one part
  f.false_mask = 1.0;
  const SegmenterMasks b = segment(s, m, f, 1);
  std::uint16_t top = 0;
  for (const std::uint16_t id : b.mask) {
    top = std::max(top, id);
  }
  EXPECT_EQ(top, 4);  // near car: 2 masks, far car: 1, the bin's false mask: 1
  EXPECT_THROW(validate(MaskFaults{.over_segment = 1.5}), std::invalid_argument);
}

}  // namespace
}  // namespace mixsup::sim
