#pragma once
// The simulated front camera: camera 2 of the frame's KITTI calibration (P2 geometry) looking at
// the same Scene the LiDAR saw, ray-cast per pixel centre with the scene's own exact primitive
// and ground intersections, and a seeded model of an image segmenter's mistakes on top
// (offline/sim/README.md "Camera and masks").

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mixsup/io/frame.hpp"
#include "mixsup/sim/scene.hpp"

namespace mixsup::sim {

// KITTI training frame 000000's image size, which synthetic_calib's P2 belongs to.
inline constexpr int kImageWidth = 1242;
inline constexpr int kImageHeight = 375;

// What the camera sees, per pixel, row-major.
struct CameraMaps {
  int width = 0;
  int height = 0;
  std::vector<std::int32_t> instance;   // label object's instance id, -1 for anything else
  std::vector<io::PointClass> cls;      // unknown for the sky
  std::vector<float> range;             // metres along the ray, kNoHit for the sky
  std::vector<std::int32_t> primitive;  // index into Scene::primitives, -1 ground or sky
};

// A LiDAR-to-camera calibration error: the camera really sits at E * (the calibrated pose),
// E a rotation and translation in the rectified camera frame. Per axis, the translation is
// U[-translation_cm, translation_cm] cm and the rotation U[-rotation_deg, rotation_deg] degrees.
struct CalibError {
  double translation_cm = 0.0;
  double rotation_deg = 0.0;
};
// E (4x4, rect frame) drawn from seed; the identity for a zero error.
[[nodiscard]] Eigen::Matrix4d draw_calib_error(const CalibError& error, std::uint64_t seed);

// calib: the frame's calibration (velo = the frame's point frame); velo_height: how far above
// the road under the sensor the frame's origin is (SensorConfig: frame_height if set, else
// mount_height); error: E above. Throws std::invalid_argument for a non-positive size.
[[nodiscard]] CameraMaps render_camera(const Scene& scene, const io::Calib& calib,
                                       float velo_height, int width = kImageWidth,
                                       int height = kImageHeight,
                                       const Eigen::Matrix4d& error = Eigen::Matrix4d::Identity());

// A segmenter's mistakes, each with its own parameter; all zero = the true masks.
struct MaskFaults {
  double over_segment = 0.3;  // an object's mask splits into two (its parts in two groups)
  double bleed = 0.3;         // a mask bleeds over farther surfaces next to it
  int bleed_pixels = 6;       //   by this many pixels (at depth edges: > bleed_depth farther)
  double bleed_depth = 1.0;   //   metres
  double miss_far = 0.5;      // an object beyond miss_far_m (BEV, from the sensor) is missed
  double miss_far_m = 45.0;
  double miss_small = 0.5;  // an object of fewer than miss_small_pixels pixels is missed
  int miss_small_pixels = 150;
  double false_mask = 0.1;  // a clutter part of >= 100 pixels gets a mask of a label class
  double confusion = 0.03;  // a mask takes another label class
};
[[nodiscard]] MaskFaults no_mask_faults() noexcept;
// Throws std::invalid_argument naming a probability outside [0, 1] or a negative size.
void validate(const MaskFaults& faults);

// The segmenter's output: mask ids from 1 (0: no mask) and each pixel's class, -1 or an
// io::ObjectClass value; a pixel has a class exactly when it has a mask.
struct SegmenterMasks {
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> mask;
  std::vector<std::int8_t> cls;
};

// Deterministic in (scene, maps, faults, seed): same inputs, same masks, on every platform.
[[nodiscard]] SegmenterMasks segment(const Scene& scene, const CameraMaps& maps,
                                     const MaskFaults& faults, std::uint64_t seed);

}  // namespace mixsup::sim
