#include "mixsup/train/assign/loss.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "mixsup/detectors/decode.hpp"
#include "mixsup/train/assign/error.hpp"

#include "loss_math.hpp"

namespace mixsup::train {
namespace {

using loss_math::check_size;
using loss_math::power;
using loss_math::sigmoid;
using loss_math::softplus;

constexpr double kClampLo = 1e-4;
constexpr double kClampHi = 1.0 - 1e-4;

}  // namespace

double focal_loss(std::span<const float> logits, std::span<const float> target, double normaliser,
                  const FocalLossConfig& config, std::span<float> grad) {
  check_size(target.size(), logits.size(), "focal_loss: target");
  if (!grad.empty()) {
    check_size(grad.size(), logits.size(), "focal_loss: grad");
  }
  const double a = config.alpha;
  const double b = config.beta;
  const double inv_n = 1.0 / std::max(1.0, normaliser);
  double sum = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const double x = logits[i];
    const double gt = target[i];
    double p = sigmoid(x);
    double q = sigmoid(-x);  // 1 - p, without cancellation near p = 1
    double log_p = -softplus(-x);
    double log_q = -softplus(x);
    bool clamped = false;
    if (config.clamp && (p < kClampLo || p > kClampHi)) {
      p = std::clamp(p, kClampLo, kClampHi);
      q = 1.0 - p;
      log_p = std::log(p);
      log_q = std::log(q);
      clamped = true;  // torch.clamp passes no gradient outside its range
    }
    double loss = 0.0;
    double d = 0.0;  // d loss / d x (before 1 / N)
    if (gt >= 1.0) {
      const double qa = power(q, a);
      loss = -qa * log_p;
      d = qa * (a * p * log_p - q);
    } else {
      const double w = power(1.0 - gt, b);
      const double pa = power(p, a);
      loss = -w * pa * log_q;
      d = w * pa * (p - a * q * log_q);
    }
    sum += loss;
    if (!grad.empty()) {
      grad[i] = clamped ? 0.0F : static_cast<float>(d * inv_n);
    }
  }
  return sum * inv_n;
}

namespace {

// l1_loss takes the channels before kSinYaw one by one and the yaw pair last.
static_assert(kSinYaw + 1 == kCosYaw && kCosYaw + 1 == kNumRegressionChannels);

double sign(double x) noexcept {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

// The yaw pair's share of l1_loss (see RegressionLossConfig::heading_weight); grad, when not
// empty, gets its gradient times inv_n added.
double yaw_pair_l1(std::span<const float> pred, const RegressionEntry& e,
                   const RegressionLossConfig& config, std::span<float> grad, double inv_n) {
  const std::array<double, 2> w = {config.weights[kSinYaw], config.weights[kCosYaw]};
  const std::array<double, 2> to_yaw = {pred[0] - e.target[kSinYaw], pred[1] - e.target[kCosYaw]};
  const std::array<double, 2> to_reverse = {pred[0] + e.target[kSinYaw],
                                            pred[1] + e.target[kCosYaw]};
  const auto l1 = [&](const std::array<double, 2>& d) {
    return w[0] * std::fabs(d[0]) + w[1] * std::fabs(d[1]);
  };
  const double h = config.heading_weight;
  const double yaw = l1(to_yaw);
  const double reverse = l1(to_reverse);
  const bool reverse_nearer = reverse < yaw;
  if (!grad.empty()) {
    for (std::size_t c = 0; c < 2; ++c) {
      const double nearer = reverse_nearer ? to_reverse[c] : to_yaw[c];
      const double g = w[c] * (h * sign(to_yaw[c]) + (1.0 - h) * sign(nearer));
      grad[c] += static_cast<float>(g * inv_n);
    }
  }
  return h * yaw + (1.0 - h) * std::min(yaw, reverse);
}

}  // namespace

double l1_loss(std::span<const float> regression, std::span<const RegressionEntry> entries,
               double normaliser, const RegressionLossConfig& config, std::span<float> grad) {
  if (regression.size() % kNumRegressionChannels != 0) {
    throw AssignError("l1_loss: regression map of " + std::to_string(regression.size()) +
                      " values is not a multiple of " + std::to_string(kNumRegressionChannels));
  }
  if (!grad.empty()) {
    check_size(grad.size(), regression.size(), "l1_loss: grad");
    std::fill(grad.begin(), grad.end(), 0.0F);
  }
  const std::size_t pixels = regression.size() / kNumRegressionChannels;
  const double inv_n = 1.0 / std::max(1.0, normaliser);
  double sum = 0.0;
  for (const RegressionEntry& e : entries) {
    if (e.pixel >= pixels) {
      throw AssignError("l1_loss: entry at pixel " + std::to_string(e.pixel) + " of a map of " +
                        std::to_string(pixels));
    }
    const std::size_t base = static_cast<std::size_t>(e.pixel) * kNumRegressionChannels;
    for (std::size_t c = 0; c < kSinYaw; ++c) {
      const double diff = static_cast<double>(regression[base + c]) - e.target[c];
      const double w = config.weights[c];
      sum += w * std::fabs(diff);
      if (!grad.empty()) {
        grad[base + c] += static_cast<float>(w * sign(diff) * inv_n);
      }
    }
    sum += yaw_pair_l1(regression.subspan(base + kSinYaw, 2), e, config,
                       grad.empty() ? grad : grad.subspan(base + kSinYaw, 2), inv_n);
  }
  return sum * inv_n;
}

double direction_loss(std::span<const float> direction, std::span<const RegressionEntry> entries,
                      double normaliser, std::span<float> grad) {
  if (direction.size() % 2 != 0) {
    throw AssignError("direction_loss: map of " + std::to_string(direction.size()) +
                      " values is not a multiple of 2");
  }
  if (!grad.empty()) {
    check_size(grad.size(), direction.size(), "direction_loss: grad");
    std::fill(grad.begin(), grad.end(), 0.0F);
  }
  const std::size_t pixels = direction.size() / 2;
  const double inv_n = 1.0 / std::max(1.0, normaliser);
  double sum = 0.0;
  for (const RegressionEntry& e : entries) {
    if (e.pixel >= pixels) {
      throw AssignError("direction_loss: entry at pixel " + std::to_string(e.pixel) +
                        " of a map of " + std::to_string(pixels));
    }
    const auto target = static_cast<std::size_t>(
        detectors::direction_bin(std::atan2(e.target[kSinYaw], e.target[kCosYaw])));
    const std::size_t base = static_cast<std::size_t>(e.pixel) * 2;
    sum += loss_math::two_bin_cross_entropy(&direction[base], target, inv_n,
                                            grad.empty() ? nullptr : &grad[base]);
  }
  return sum * inv_n;
}

CenterLoss center_loss(std::span<const float> heatmap_logits, std::span<const float> regression,
                       const Targets& targets, const CenterLossConfig& config,
                       std::span<float> grad_heatmap, std::span<float> grad_regression) {
  check_size(regression.size(), targets.regression.size(), "center_loss: regression");
  CenterLoss out;
  out.heatmap = focal_loss(heatmap_logits, targets.heatmap, static_cast<double>(targets.num_peaks),
                           config.focal, grad_heatmap);
  out.regression = l1_loss(regression, targets.entries, static_cast<double>(targets.num_box_labels),
                           config.regression, grad_regression);
  const auto w = static_cast<float>(config.regression_weight);
  for (float& v : grad_regression) {
    v *= w;
  }
  out.total = out.heatmap + config.regression_weight * out.regression;
  return out;
}

}  // namespace mixsup::train
