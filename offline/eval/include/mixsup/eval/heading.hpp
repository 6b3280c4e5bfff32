#pragma once
// Whether detections point the right way. KITTI's AP cannot tell a box from the same box turned
// by 180 degrees; a tracker or planner can. A matched object is "flipped" when its detected yaw
// differs from the true yaw by more than 90 degrees.

#include <array>
#include <cstddef>
#include <span>

#include "mixsup/eval/config.hpp"
#include "mixsup/eval/evaluate.hpp"

namespace mixsup::eval {

struct HeadingStats {
  std::size_t matched = 0;
  std::size_t flipped = 0;
  std::size_t matched_dense = 0;  // of ground truth with at least `min_points` LiDAR points
  std::size_t flipped_dense = 0;
  [[nodiscard]] double rate() const noexcept {
    return matched > 0 ? static_cast<double>(flipped) / static_cast<double>(matched) : 0.0;
  }
  [[nodiscard]] double dense_rate() const noexcept {
    return matched_dense > 0
               ? static_cast<double>(flipped_dense) / static_cast<double>(matched_dense)
               : 0.0;
  }
};

// |a - b| wrapped to [0, pi].
[[nodiscard]] double yaw_error(double a, double b) noexcept;

// Per class (index io::ObjectClass): detections of the class with score >= min_score, by
// descending score, each take the unmatched ground truth object of the class (difficulty
// easy, moderate or hard) of greatest BEV IoU above the class's BEV threshold in `config`.
[[nodiscard]] std::array<HeadingStats, io::kNumObjectClasses> heading_flips(
    std::span<const FrameObjects> frames, const EvalConfig& config, double min_score = 0.0,
    std::int32_t min_points = 20);

}  // namespace mixsup::eval
