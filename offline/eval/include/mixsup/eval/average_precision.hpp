#pragma once
// The devkit's precision-recall sampling and its two averages. A curve is sampled at up to 41
// detection-score thresholds chosen from the scores of the true positives so that the recall
// they give is as near as possible to 0, 1/40, 2/40, ..., 1 (getThresholds). Precision at
// sample i is then replaced by the maximum precision of samples i and beyond (the "max over
// higher recall" envelope), and samples past the last threshold are 0.
//   R40 = mean of samples 1..40 (recall 0 is left out; Simonelli et al., 2019)
//   R11 = mean of samples 0, 4, 8, ..., 40 (the original 11-point average)
// both times 100. Sample i stands for recall i/40 only when there are 41 or more valid ground
// truth objects; with fewer, even a perfect detector scores below 100 (40 objects: R40 97.5).

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "mixsup/eval/config.hpp"

namespace mixsup::eval {

inline constexpr std::size_t kRecallSamples = 41;
using PrecisionSamples = std::array<double, kRecallSamples>;

// getThresholds: `scores` are the true positives' scores in any order, `num_gt` the number of
// valid ground truth objects (the recall denominator). Returns at most 41 scores, descending.
[[nodiscard]] std::vector<double> recall_thresholds(std::vector<double> scores, std::size_t num_gt);

// The envelope: raw[i] for i < raw.size(), max over j >= i; 0 beyond raw.size(). At most 41.
[[nodiscard]] PrecisionSamples interpolate_precision(std::span<const double> raw);

// In percent.
[[nodiscard]] double average_precision(const PrecisionSamples& precision,
                                       Interpolation interpolation) noexcept;

}  // namespace mixsup::eval
