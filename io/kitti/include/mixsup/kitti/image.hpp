#pragma once
// Camera 2's view of LiDAR-frame boxes: the 2-D box, truncation and observation angle that a
// label_2 row carries, computed through the calib (for synthetic data and for detections).

#include <array>

#include "mixsup/geometry/box.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::kitti {

struct ImageSize {
  int width = 1242;  // KITTI's most common image size
  int height = 375;
};

struct ImageBox {
  bool visible = false;           // some part projects into the image, in front of the camera
  std::array<float, 4> bbox2d{};  // left, top, right, bottom, clipped to the image; 0 if hidden
  float truncation = 1.0F;        // 1 - clipped area / unclipped area of the 2-D box
};

// The box's 12 edges are cut at 0.1 m in front of the camera, projected through P2, and their
// bounding rectangle clipped to [0, width - 1] x [0, height - 1].
[[nodiscard]] ImageBox project_box(const geometry::Box& box, const io::Calib& calib,
                                   ImageSize size = {});

// KITTI's alpha: rotation_y - atan2(x, z) of the bottom centre, in (-pi, pi].
[[nodiscard]] float observation_angle(const geometry::Box& box, const io::Calib& calib);

// Fills bbox2d, truncation and alpha of every object but DontCare from frame.calib; occlusion,
// difficulty and score stay as they are. Throws std::invalid_argument if the frame has no calib.
void fill_image_fields(io::Frame& frame, int image_w = 1242, int image_h = 375);

}  // namespace mixsup::kitti
