#pragma once
// Evaluation within the detector's grid. The synthetic world is 360 degrees and a detector sees
// only its grid: ground truth whose centre lies outside becomes Difficulty::unknown (ignored,
// neither a miss nor a match) and detections outside are dropped, as KITTI evaluates only
// objects in the camera's field of view.

#include <span>
#include <vector>

#include "mixsup/detectors/config.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::cli {

inline bool in_grid(const detectors::PillarGrid& g, const geometry::Box& b) noexcept {
  return b.x >= g.x_min && b.x < g.x_max && b.y >= g.y_min && b.y < g.y_max;
}

inline void restrict_to_grid(const detectors::PillarGrid& grid,
                             std::span<std::vector<io::Object>> ground_truth,
                             std::span<std::vector<io::Object>> predictions) {
  for (std::vector<io::Object>& frame : ground_truth) {
    for (io::Object& o : frame) {
      if (o.type != io::ObjectType::dont_care && !in_grid(grid, o.box)) {
        o.difficulty = io::Difficulty::unknown;
      }
    }
  }
  for (std::vector<io::Object>& frame : predictions) {
    std::erase_if(frame, [&](const io::Object& o) { return !in_grid(grid, o.box); });
  }
}

}  // namespace mixsup::cli
