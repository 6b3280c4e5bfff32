#include "mixsup/eval/average_precision.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <string>

namespace mixsup::eval {

std::vector<double> recall_thresholds(std::vector<double> scores, std::size_t num_gt) {
  if (scores.size() > num_gt) {
    throw std::invalid_argument("recall_thresholds: " + std::to_string(scores.size()) +
                                " true positives but only " + std::to_string(num_gt) +
                                " ground truth objects");
  }
  std::sort(scores.begin(), scores.end(), std::greater<>());
  std::vector<double> thresholds;
  const double n = static_cast<double>(num_gt);
  const double step = 1.0 / (static_cast<double>(kRecallSamples) - 1.0);
  // Accumulated like the devkit (not k * step), so the same scores pick the same thresholds.
  double current = 0.0;
  for (std::size_t i = 0; i < scores.size(); ++i) {
    const bool last = i + 1 == scores.size();
    const double left = static_cast<double>(i + 1) / n;
    const double right = last ? left : static_cast<double>(i + 2) / n;
    // Skip this score when the next one lands nearer to the recall sample being sought.
    if (!last && (right - current) < (current - left)) {
      continue;
    }
    thresholds.push_back(scores[i]);
    current += step;
  }
  // The devkit writes past its 41 samples only if recall could exceed 1, which the check above
  // rules out; keep the bound explicit all the same.
  if (thresholds.size() > kRecallSamples) {
    thresholds.resize(kRecallSamples);
  }
  return thresholds;
}

PrecisionSamples interpolate_precision(std::span<const double> raw) {
  if (raw.size() > kRecallSamples) {
    throw std::invalid_argument("interpolate_precision: " + std::to_string(raw.size()) +
                                " samples, at most 41");
  }
  PrecisionSamples out{};
  double running = 0.0;
  for (std::size_t i = raw.size(); i-- > 0;) {
    running = std::max(running, raw[i]);
    out[i] = running;
  }
  return out;
}

double average_precision(const PrecisionSamples& precision, Interpolation interpolation) noexcept {
  double sum = 0.0;
  if (interpolation == Interpolation::r40) {
    for (std::size_t i = 1; i < kRecallSamples; ++i) {
      sum += precision[i];
    }
    return sum / 40.0 * 100.0;
  }
  for (std::size_t i = 0; i < kRecallSamples; i += 4) {
    sum += precision[i];
  }
  return sum / 11.0 * 100.0;
}

}  // namespace mixsup::eval
