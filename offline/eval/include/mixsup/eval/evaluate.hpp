#pragma once
// KITTI-style average precision of 3-D detections (evaluate_object.cpp of the KITTI devkit,
// restated on mixsup's LiDAR-frame boxes with rotated BEV and 3-D IoU).
//
// For each class, level and metric, every frame's objects are sorted into:
//   ground truth: valid (the class, meeting the level) | ignored (the class but failing the
//     level, or the neighbouring class: Van for Car, Person_sitting for Pedestrian) | not
//     considered (anything else; DontCare rows only mark regions);
//   detections: valid (the class) | ignored (2-D box lower than the level's minimum height,
//     when that rule is on; any class, as in the devkit) | not considered (other classes).
// A ground truth object takes the unassigned detection of highest IoU (strictly above the
// threshold), preferring valid detections to ignored ones. Valid to valid is a true positive;
// a pair with an ignored side is neither TP nor FP; valid ground truth left alone is a false
// negative; valid detections left alone are false positives unless a DontCare region holds
// them. The curve's thresholds come from the true positives' scores, where each ground truth
// object takes the overlapping detection of highest score (average_precision.hpp).

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "mixsup/eval/average_precision.hpp"
#include "mixsup/eval/config.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::eval {

// One frame: its label rows (DontCare included) and the detector's output, scores in
// Object::score. Types that are not Car, Pedestrian or Cyclist among predictions are skipped.
struct FrameObjects {
  std::span<const io::Object> ground_truth;
  std::span<const io::Object> predictions;
};

struct Counts {
  std::size_t tp = 0;
  std::size_t fp = 0;
  std::size_t fn = 0;
};

// One class at one level under one metric.
struct Curve {
  std::size_t num_gt = 0;          // valid ground truth: the recall denominator
  std::size_t num_ignored_gt = 0;  // of the class but failing the level, or neighbours
  std::vector<double> thresholds;  // scores, descending; at most 41
  std::vector<Counts> counts;      // at each threshold (detections with score >= it)
  std::vector<double> recall;      // tp / (tp + fn) at each threshold
  PrecisionSamples precision{};    // interpolated; 0 past the last threshold
  double ap_r40 = 0.0;             // percent
  double ap_r11 = 0.0;
  // Average orientation similarity, the devkit's AOS on this metric's matches: each true
  // positive adds (1 + cos(yaw error)) / 2, false positives 0; the same envelope and averages.
  PrecisionSamples aos{};
  double aos_r40 = 0.0;
  double aos_r11 = 0.0;

  // An AP needs ground truth: without any, the class is left out of the mean.
  [[nodiscard]] bool defined() const noexcept { return num_gt > 0; }
  [[nodiscard]] double ap(Interpolation interpolation) const noexcept {
    return interpolation == Interpolation::r40 ? ap_r40 : ap_r11;
  }
};

struct ClassResult {
  io::ObjectClass cls = io::ObjectClass::car;
  std::array<std::array<Curve, kLevels.size()>, kNumMetrics> curves;  // [metric][level]

  // level must be easy, moderate or hard.
  [[nodiscard]] const Curve& curve(Metric metric, io::Difficulty level) const;
};

struct EvalResult {
  EvalConfig config;
  std::size_t num_frames = 0;
  std::size_t num_predictions = 0;   // of the three classes
  std::vector<ClassResult> classes;  // Car, Pedestrian, Cyclist

  [[nodiscard]] const ClassResult& of(io::ObjectClass cls) const;
  // Mean over the classes whose curve is defined; nullopt when none is.
  [[nodiscard]] std::optional<double> mean_ap(Metric metric, io::Difficulty level,
                                              Interpolation interpolation) const;
};

// Throws std::invalid_argument naming the frame and object for a ground truth or predicted
// box that is not finite or has a non-positive size, or a non-finite score.
[[nodiscard]] EvalResult evaluate(std::span<const FrameObjects> frames,
                                  const EvalConfig& config = {});

// Convenience: ground truth from frames (points are not looked at), predictions aligned with
// them. Throws std::invalid_argument when the counts differ.
[[nodiscard]] EvalResult evaluate(std::span<const io::Frame> ground_truth,
                                  std::span<const std::vector<io::Object>> predictions,
                                  const EvalConfig& config = {});
[[nodiscard]] EvalResult evaluate(std::span<const std::vector<io::Object>> ground_truth,
                                  std::span<const std::vector<io::Object>> predictions,
                                  const EvalConfig& config = {});

}  // namespace mixsup::eval
