#include "mixsup/train/assign/anchor_loss.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "mixsup/train/assign/error.hpp"

#include "loss_math.hpp"

namespace mixsup::train {
namespace {

using loss_math::check_size;
using loss_math::power;
using loss_math::sigmoid;
using loss_math::softplus;

// Smooth L1 and its derivative.
std::array<double, 2> smooth_l1(double d, double beta) noexcept {
  const double a = std::fabs(d);
  if (a < beta) {
    return {0.5 * d * d / beta, d / beta};
  }
  return {a - 0.5 * beta, d > 0.0 ? 1.0 : -1.0};
}

void check_entries(std::span<const AnchorRegressionEntry> entries, std::size_t anchors,
                   const char* what) {
  for (const AnchorRegressionEntry& e : entries) {
    if (e.anchor >= anchors) {
      throw AssignError(std::string(what) + ": entry at anchor " + std::to_string(e.anchor) +
                        " of a map of " + std::to_string(anchors));
    }
  }
}

}  // namespace

double anchor_focal_loss(std::span<const float> logits, std::span<const AnchorLabel> labels,
                         double normaliser, const AnchorLossConfig& config, std::span<float> grad) {
  check_size(labels.size(), logits.size(), "anchor_focal_loss: labels");
  if (!grad.empty()) {
    check_size(grad.size(), logits.size(), "anchor_focal_loss: grad");
  }
  const double alpha = config.alpha;
  const double gamma = config.gamma;
  const double inv_n = 1.0 / std::max(1.0, normaliser);
  double sum = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    double d = 0.0;  // d loss / d x (before 1 / N)
    if (labels[i] != AnchorLabel::ignore) {
      const double x = logits[i];
      const double p = sigmoid(x);
      const double q = sigmoid(-x);  // 1 - p without cancellation
      if (labels[i] == AnchorLabel::positive) {
        const double log_p = -softplus(-x);
        const double qg = power(q, gamma);
        sum += -alpha * qg * log_p;
        d = alpha * qg * (gamma * p * log_p - q);
      } else {
        const double log_q = -softplus(x);
        const double pg = power(p, gamma);
        sum += -(1.0 - alpha) * pg * log_q;
        d = (1.0 - alpha) * pg * (p - gamma * q * log_q);
      }
    }
    if (!grad.empty()) {
      grad[i] = static_cast<float>(d * inv_n);
    }
  }
  return sum * inv_n;
}

double anchor_box_loss(std::span<const float> residuals,
                       std::span<const AnchorRegressionEntry> entries, double normaliser,
                       const AnchorLossConfig& config, std::span<float> grad) {
  constexpr std::size_t kR = detectors::kAnchorResiduals;
  if (residuals.size() % kR != 0) {
    throw AssignError("anchor_box_loss: map of " + std::to_string(residuals.size()) +
                      " values is not a multiple of 7");
  }
  if (!grad.empty()) {
    check_size(grad.size(), residuals.size(), "anchor_box_loss: grad");
    std::fill(grad.begin(), grad.end(), 0.0F);
  }
  check_entries(entries, residuals.size() / kR, "anchor_box_loss");
  const double inv_n = 1.0 / std::max(1.0, normaliser);
  double sum = 0.0;
  for (const AnchorRegressionEntry& e : entries) {
    const std::size_t base = static_cast<std::size_t>(e.anchor) * kR;
    for (std::size_t c = 0; c < kR; ++c) {
      const double pred = residuals[base + c];
      const double target = e.target[c];
      const bool yaw = c + 1 == kR;
      const double d = yaw ? std::sin(pred - target) : pred - target;
      const auto [loss, slope] = smooth_l1(d, config.beta);
      const double w = config.code_weights[c];
      sum += w * loss;
      if (!grad.empty()) {
        const double dd = yaw ? std::cos(pred - target) : 1.0;
        grad[base + c] += static_cast<float>(w * slope * dd * inv_n);
      }
    }
  }
  return sum * inv_n;
}

double anchor_direction_loss(std::span<const float> direction,
                             std::span<const AnchorRegressionEntry> entries, double normaliser,
                             std::span<float> grad) {
  if (direction.size() % 2 != 0) {
    throw AssignError("anchor_direction_loss: map of " + std::to_string(direction.size()) +
                      " values is not a multiple of 2");
  }
  if (!grad.empty()) {
    check_size(grad.size(), direction.size(), "anchor_direction_loss: grad");
    std::fill(grad.begin(), grad.end(), 0.0F);
  }
  check_entries(entries, direction.size() / 2, "anchor_direction_loss");
  const double inv_n = 1.0 / std::max(1.0, normaliser);
  double sum = 0.0;
  for (const AnchorRegressionEntry& e : entries) {
    const std::size_t base = static_cast<std::size_t>(e.anchor) * 2;
    const auto target = static_cast<std::size_t>(e.direction == 1 ? 1 : 0);
    sum += loss_math::two_bin_cross_entropy(&direction[base], target, inv_n,
                                            grad.empty() ? nullptr : &grad[base]);
  }
  return sum * inv_n;
}

AnchorLoss anchor_loss(std::span<const float> logits, std::span<const float> residuals,
                       std::span<const float> direction, const AnchorTargets& targets,
                       const AnchorLossConfig& config, std::span<float> grad_logits,
                       std::span<float> grad_residuals, std::span<float> grad_direction) {
  AnchorLoss out;
  const auto boxes = static_cast<double>(targets.box_positives);
  out.classification = anchor_focal_loss(
      logits, targets.labels, static_cast<double>(targets.positives), config, grad_logits);
  out.box = anchor_box_loss(residuals, targets.entries, boxes, config, grad_residuals);
  out.direction = anchor_direction_loss(direction, targets.entries, boxes, grad_direction);
  for (float& g : grad_residuals) {
    g *= static_cast<float>(config.regression_weight);
  }
  for (float& g : grad_direction) {
    g *= static_cast<float>(config.direction_weight);
  }
  out.total = out.classification + config.regression_weight * out.box +
              config.direction_weight * out.direction;
  return out;
}

}  // namespace mixsup::train
