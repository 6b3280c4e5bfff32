#pragma once
// Greedy non-maximum suppression. Candidates are ranked by score (highest first; ties by lower
// index; NaN scores rank last), the best pre_max are considered, and at most post_max are kept.
// Nothing is allocated: the caller passes the scratch and the output.

#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/footprint.hpp"
#include "mixsup/geometry/status.hpp"

namespace mixsup::geometry {

struct NmsLimits {
  std::size_t pre_max;   // top-K before suppression
  std::size_t post_max;  // top-K after suppression
};

struct NmsResult {
  Status status = Status::ok;
  std::size_t kept = 0;  // keep[0, kept) holds indices into the input, best first
};

// Scratch for n candidates: order holds n indices; footprints (rotated NMS only) holds
// min(n, pre_max, post_max) entries. The work is bounded by min(n, pre_max) * post_max
// overlap tests.
struct NmsScratch {
  std::span<std::int32_t> order;
  std::span<BevFootprint> footprints;
};

// Suppresses a candidate whose rotated BEV IoU with a kept one is > iou_threshold.
[[nodiscard]] NmsResult nms_bev(std::span<const Box> boxes, std::span<const float> scores,
                                float iou_threshold, NmsLimits limits, NmsScratch scratch,
                                std::span<std::int32_t> keep) noexcept;

// CenterPoint's circle NMS: suppresses a candidate whose BEV centre lies within radius metres
// (distance <= radius) of a kept one. Needs only scratch.order. CenterPoint's configs give
// "min_radius" as a squared distance: pass its square root here.
[[nodiscard]] NmsResult nms_circle(std::span<const Box> boxes, std::span<const float> scores,
                                   float radius, NmsLimits limits, NmsScratch scratch,
                                   std::span<std::int32_t> keep) noexcept;

}  // namespace mixsup::geometry
