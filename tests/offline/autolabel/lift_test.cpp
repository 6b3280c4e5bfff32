#include "mixsup/autolabel/lift.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "hand_frame.hpp"

namespace mixsup::autolabel {
namespace {

using test::hand_calib;
using test::kHeight;
using test::kWidth;

TEST(LiftTest, PointsTakeTheMaskAndClassOfTheirPixel) {
  MaskImage m(kWidth, kHeight);
  // Mask 7, a car, over pixels u 12..14, v 4..6; a pedestrian class without mask at (3, 5).
  for (int v = 4; v <= 6; ++v) {
    for (int u = 12; u <= 14; ++u) {
      m.mask[m.index(u, v)] = 7;
      m.cls[m.index(u, v)] = mask_class_code(io::ObjectType::car);
    }
  }
  m.cls[m.index(3, 5)] = mask_class_code(io::ObjectType::pedestrian);
  const std::vector<geometry::Point> points{
      {10.0F, -3.0F, 0.0F, 0.0F},   // pixel (13, 5): in mask 7
      {10.0F, -1.0F, 0.0F, 0.0F},   // pixel (11, 5): no mask, background
      {10.0F, 7.0F, 0.0F, 0.0F},    // pixel (3, 5): pedestrian class, no mask
      {-10.0F, 3.0F, 0.0F, 0.0F},   // behind the camera (it would project onto the mask)
      {10.0F, -30.0F, 0.0F, 0.0F},  // pixel (40, 5): outside the image
      {0.05F, 0.0F, 0.0F, 0.0F},    // nearer than kMinDepth
  };
  const PointMasks p = lift_masks(points, hand_calib(), m);
  EXPECT_EQ(p.mask, (std::vector<std::uint16_t>{7, 0, 0, 0, 0, 0}));
  EXPECT_EQ(p.cls[0], mask_class_code(io::ObjectType::car));
  EXPECT_EQ(p.cls[1], 0);
  EXPECT_EQ(p.cls[2], mask_class_code(io::ObjectType::pedestrian));
  EXPECT_EQ(p.in_image, (std::vector<std::uint8_t>{1, 1, 1, 0, 0, 0}));
  EXPECT_EQ(in_image(points, hand_calib(), kWidth, kHeight), p.in_image);
  const Segments s = segments_of(p);
  EXPECT_EQ(s.instance, (std::vector<std::int32_t>{7, -1, -1, -1, -1, -1}));
}

TEST(LiftTest, AMaskTakesTheMostFrequentClassOfItsPixels) {
  MaskImage m(kWidth, kHeight);
  for (int u = 0; u < 5; ++u) {
    m.mask[m.index(u, 0)] = 3;
    m.cls[m.index(u, 0)] = mask_class_code(u < 3 ? io::ObjectType::cyclist : io::ObjectType::car);
  }
  m.mask[m.index(9, 9)] = 4;  // all background: no thing
  const auto classes = mask_classes(m);
  EXPECT_EQ(classes[3], mask_class_code(io::ObjectType::cyclist));
  EXPECT_EQ(classes[4], 0);
  // A point on the car-coloured pixel of mask 3 still gets the mask's class.
  const std::vector<geometry::Point> points{{10.0F, 6.0F, 5.0F, 0.0F}};  // pixel (4, 0)
  const PointMasks p = lift_masks(points, hand_calib(), m);
  EXPECT_EQ(p.mask[0], 3);
  EXPECT_EQ(p.cls[0], mask_class_code(io::ObjectType::cyclist));
}

}  // namespace
}  // namespace mixsup::autolabel
