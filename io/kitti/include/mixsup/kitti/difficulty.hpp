#pragma once
// KITTI's difficulty levels, as the official devkit (evaluate_object.cpp) applies them: an
// object is at most as hard as the first level whose three limits it meets:
//   level     2-D box height    occlusion   truncation
//   Easy      > 40 px           <= 0        <= 0.15
//   Moderate  > 25 px           <= 1        <= 0.30
//   Hard      > 25 px           <= 2        <= 0.50
// Height is bottom - top of bbox2d; a height of exactly 40 px is not Easy (the devkit ignores
// ground truth with height <= the limit). Objects that meet none, and DontCare, are unknown.

#include "mixsup/io/frame.hpp"

namespace mixsup::kitti {

[[nodiscard]] io::Difficulty kitti_difficulty(const io::Object& object) noexcept;

}  // namespace mixsup::kitti
