#pragma once
// Image masks lifted to LiDAR points: each point takes the mask id and class of the pixel it
// projects to through the frame's KITTI calibration (rect = R0_rect Tr_velo_to_cam velo,
// pixel = P2 rect / z, rounded to the nearest pixel centre). Points behind the camera or outside
// the image stay unlabelled.

#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/autolabel/masks.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::autolabel {

// Points nearer than this in front of the camera are treated as behind it.
inline constexpr double kMinDepth = 0.1;

// Per point. cls: the class code (masks.hpp) of its mask, or of its pixel where it has no mask;
// 0 = background or unlabelled. mask: 0 = "none" (no mask; with a class this is a foreground
// point that no mask claimed).
struct PointMasks {
  std::vector<std::uint16_t> mask;
  std::vector<std::uint8_t> cls;
  std::vector<std::uint8_t> in_image;  // 1 where the point projects into the image
};

// Each mask's class: the most frequent non-zero class code of its pixels (ties to the lower
// code), 0 for a mask without any; indexed by mask id (65536 entries).
[[nodiscard]] std::vector<std::uint8_t> mask_classes(const MaskImage& masks);

// 1 for each point that projects into a width x height image (the camera's field of view).
[[nodiscard]] std::vector<std::uint8_t> in_image(std::span<const geometry::Point> points,
                                                 const io::Calib& calib, int width, int height);

[[nodiscard]] PointMasks lift_masks(std::span<const geometry::Point> points, const io::Calib& calib,
                                    const MaskImage& masks);

// Per point instance segments: instance -1 = none; cls as above (0 where instance is -1).
struct Segments {
  std::vector<std::int32_t> instance;
  std::vector<std::uint8_t> cls;
};

// The lifted masks as they are (no refinement): a point is in segment m when its mask is m.
[[nodiscard]] Segments segments_of(const PointMasks& lifted);

}  // namespace mixsup::autolabel
