#pragma once
// Recall, precision and false positives per frame at fixed score thresholds: what a planner on
// a vehicle sees of a detector, which AP (an average over every threshold) hides.
//
// Per frame and class, detections with score >= s are matched greedily, highest score first,
// each to the unmatched ground truth of its class with the highest BEV IoU >= the threshold.
// Ground truth of Difficulty::unknown (too few points or pixels, or outside the evaluated
// region) and of the neighbouring class (Van for Car, Person_sitting for Pedestrian) is
// "ignored": a detection matched to it counts neither way, and valid ground truth is preferred.
// An unmatched detection is a false positive; unmatched valid ground truth a miss. DontCare
// regions excuse nothing (they have no 3-D extent).

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "mixsup/eval/evaluate.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::eval {

struct OperatingPointConfig {
  std::vector<float> scores{0.3F, 0.5F};
  float iou_bev = 0.5F;
};

struct ClassAtScore {
  std::size_t ground_truth = 0;  // valid objects of the class
  std::size_t true_positives = 0;
  std::size_t false_positives = 0;
  std::size_t ignored = 0;  // detections matched to ignored ground truth
  [[nodiscard]] double recall() const noexcept {
    return ground_truth > 0
               ? static_cast<double>(true_positives) / static_cast<double>(ground_truth)
               : 0.0;
  }
  [[nodiscard]] double precision() const noexcept {
    const std::size_t n = true_positives + false_positives;
    return n > 0 ? static_cast<double>(true_positives) / static_cast<double>(n) : 0.0;
  }
};

struct OperatingPoints {
  OperatingPointConfig config;
  std::size_t frames = 0;
  // [class][score index]
  std::array<std::vector<ClassAtScore>, io::kNumObjectClasses> at{};
  [[nodiscard]] double false_positives_per_frame(std::size_t score_index) const noexcept;
};

// Throws std::invalid_argument for an empty score list, a score outside [0, 1] or an IoU
// outside (0, 1].
[[nodiscard]] OperatingPoints operating_points(std::span<const FrameObjects> frames,
                                               const OperatingPointConfig& config = {});

// A markdown table: class, score, ground truth, TP, FP, recall, precision, FP per frame.
[[nodiscard]] std::string format_operating_points(const OperatingPoints& p);

}  // namespace mixsup::eval
