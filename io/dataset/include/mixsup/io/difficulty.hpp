#pragma once
// Difficulty of synthetic objects: KITTI's intent (near and visible is easy) restated for a
// 360-degree LiDAR without a camera, so objects behind the car count too. Defined in
// offline/sim/README.md. The simulator applies it when it makes a frame, and the data-set
// reader applies it again to frames with point labels, since label_2 has no column for it.

#include "mixsup/io/frame.hpp"

namespace mixsup::io {

struct SyntheticDifficultyRules {
  float easy_range = 30.0F;  // BEV metres
  float moderate_range = 50.0F;
  float easy_visible = 0.8F;      // visible fraction for occlusion 0
  float moderate_visible = 0.4F;  // ... and for occlusion 1
  int min_points = 5;             // fewer points: Difficulty::unknown
};

[[nodiscard]] Difficulty synthetic_difficulty(float bev_range, int occlusion, int num_points,
                                              const SyntheticDifficultyRules& rules = {}) noexcept;

}  // namespace mixsup::io
