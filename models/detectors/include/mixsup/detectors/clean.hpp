#pragma once
// The last step before detections leave the runtime: what a planner should never see. In one
// pass over a frame's detections, in place, without allocation:
//   1. a detection with a non-finite score or box field is dropped (counted: non_finite);
//   2. one scoring below min_score is dropped (below_score);
//   3. the rest are ordered best first (stable: equal scores keep their order);
//   4. class-agnostic duplicates: a detection of another class than a better kept one, at the
//      same place (BEV centre distance < duplicate_distance, or rotated BEV IoU >
//      duplicate_iou), is dropped (duplicates). Same-class overlaps are the decoder's NMS's;
//   5. at most max_objects are kept (capped: how many more there were).

#include <cstddef>
#include <span>

#include "mixsup/detectors/decode.hpp"

namespace mixsup::detectors {

struct CleanOptions {
  float min_score = 0.0F;           // below: dropped (0: every finite score stays)
  float duplicate_distance = 0.0F;  // metres; <= 0: no distance test
  float duplicate_iou = 1.0F;       // BEV IoU above this: a duplicate; >= 1: no IoU test
  std::size_t max_objects = 0;      // 0: no cap
};

struct CleanStats {
  std::size_t non_finite = 0;
  std::size_t below_score = 0;
  std::size_t duplicates = 0;
  std::size_t capped = 0;
};

// Null when usable, else what is wrong (a negative or non-finite threshold, a NaN IoU).
[[nodiscard]] const char* check(const CleanOptions& options) noexcept;

// Cleans dets in place; the kept detections are dets[0, returned), best first. `stats` is
// overwritten.
[[nodiscard]] std::size_t clean_detections(std::span<Detection> dets, const CleanOptions& options,
                                           CleanStats& stats) noexcept;

}  // namespace mixsup::detectors
