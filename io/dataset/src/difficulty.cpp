#include "mixsup/io/difficulty.hpp"

namespace mixsup::io {

Difficulty synthetic_difficulty(float bev_range, int occlusion, int num_points,
                                const SyntheticDifficultyRules& rules) noexcept {
  if (num_points < rules.min_points) {
    return Difficulty::unknown;
  }
  if (bev_range <= rules.easy_range && occlusion == 0) {
    return Difficulty::easy;
  }
  if (bev_range <= rules.moderate_range && occlusion <= 1) {
    return Difficulty::moderate;
  }
  return Difficulty::hard;
}

}  // namespace mixsup::io
