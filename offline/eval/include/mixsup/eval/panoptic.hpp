#pragma once
// Panoptic quality on thing classes (docs/method.md section 5), over points: a predicted and a
// true segment match when their point IoU is above 0.5 and their classes agree (greedily by
// IoU, each used once); SQ = mean IoU of the matches, RQ = TP / (TP + FP/2 + FN/2),
// PQ = SQ * RQ. An unmatched segment of fewer than 15 (scored) points is neither a false
// positive nor a false negative.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/io/frame.hpp"

namespace mixsup::eval {

inline constexpr double kPanopticMatchIou = 0.5;
inline constexpr std::size_t kPanopticMinPoints = 15;

struct PanopticSegment {
  io::ObjectClass cls = io::ObjectClass::car;
  std::vector<std::uint32_t> points;  // point ids of one frame, distinct
};

struct PanopticCounts {
  std::size_t tp = 0;
  std::size_t fp = 0;
  std::size_t fn = 0;
  double iou_sum = 0.0;  // over the matches

  [[nodiscard]] double sq() const noexcept;
  [[nodiscard]] double rq() const noexcept;
  [[nodiscard]] double pq() const noexcept { return sq() * rq(); }
  [[nodiscard]] bool empty() const noexcept { return tp + fp + fn == 0; }
};

struct PanopticReport {
  std::array<PanopticCounts, io::kNumObjectClasses> classes{};
  // Means over the classes that occur (TP + FP + FN > 0), as panoptic quality is averaged.
  [[nodiscard]] double pq() const noexcept;
  [[nodiscard]] double sq() const noexcept;
  [[nodiscard]] double rq() const noexcept;
};

// Adds one frame. scored: one flag per point of the frame (e.g. inside the camera's view);
// points without it are left out of every segment before matching. Segments within each list
// may overlap; ids outside scored's size throw std::out_of_range.
void add_frame(PanopticReport& report, std::span<const PanopticSegment> predicted,
               std::span<const PanopticSegment> truth, std::span<const std::uint8_t> scored);

// The true thing segments of a frame with per-point labels: the points of each label-class
// object's instance id.
[[nodiscard]] std::vector<PanopticSegment> true_segments(const io::Frame& frame);

}  // namespace mixsup::eval
