#pragma once
// The CenterPoint losses with MixSup's normalisers (docs/method.md section 3), with their gradients
// with respect to the head's outputs, for the trainer's backward.
//
// Focal loss (CenterNet, alpha 2, beta 4) on logits x, p = sigmoid(x), target g:
//   g == 1:  -(1 - p)^alpha log p
//   g <  1:  -(1 - g)^beta p^alpha log(1 - p)
// summed over every pixel and class and divided by max(1, normaliser); the normaliser is the
// number of peaks (boxes + clusters). Computed from x directly, log p = -softplus(-x) and
// log(1 - p) = -softplus(x), in double, with no clamp: CenterPoint clamps p to
// [1e-4, 1 - 1e-4], which caps the loss but also zeroes the gradient of every saturated logit
// (a confident false positive would stop learning). FocalLossConfig::clamp restores
// CenterPoint's behaviour exactly (loss from the clamped p, zero gradient where it clamps).
//
// L1 regression: sum over box labels e and channels c of weight[c] |pred[e.pixel, c] -
// e.target[c]|, divided by max(1, normaliser) (the number of box labels). Gradient
// weight[c] sign(diff) / N, 0 at diff == 0; entries sharing a pixel both count.

#include <array>
#include <cstddef>
#include <span>

#include "mixsup/train/assign/assign.hpp"
#include "mixsup/train/assign/head_geometry.hpp"

namespace mixsup::train {

struct FocalLossConfig {
  double alpha = 2.0;
  double beta = 4.0;
  bool clamp = false;  // true: CenterPoint's clamp of p to [1e-4, 1 - 1e-4]
};

struct RegressionLossConfig {
  std::array<double, kNumRegressionChannels> weights = {1, 1, 1, 1, 1, 1, 1, 1};
  // The (sin, cos) yaw pair's L1 is heading_weight * L1(to the yaw) + (1 - heading_weight) *
  // min(L1(to the yaw), L1(to the yaw + pi)). 1 is CenterPoint's plain L1. Where the points do
  // not tell a car's front from its back, plain L1 pulls the pair towards the mean of the two
  // headings, near (0, 0), and its atan2 is then any angle; the min term lets the pair settle
  // on one of them, and the heading term still picks the true one where it can be told.
  double heading_weight = 1.0;
};

// Loss value; grad (same size as logits, or empty to skip) is overwritten with d loss / d x.
// The normaliser is passed in so a trainer can normalise by the peaks of a whole batch.
// Throws AssignError when the spans differ in size.
[[nodiscard]] double focal_loss(std::span<const float> logits, std::span<const float> target,
                                double normaliser, const FocalLossConfig& config,
                                std::span<float> grad);

// regression: the head's [rows, cols, 8] map. grad (same size, or empty) is overwritten: zero
// except at the entries' pixels. Throws AssignError for a size mismatch or a pixel outside.
[[nodiscard]] double l1_loss(std::span<const float> regression,
                             std::span<const RegressionEntry> entries, double normaliser,
                             const RegressionLossConfig& config, std::span<float> grad);

// direction: the head's [rows, cols, 2] direction logits (detectors::kDirectionOutput). The
// softmax cross-entropy, at each entry's pixel, of the direction bin of the entry's target yaw
// (detectors::direction_bin): box labels only, as MixSup's geometry. grad (same size, or empty)
// is overwritten: zero except at the entries' pixels. Throws AssignError for a size mismatch or
// a pixel outside the map.
[[nodiscard]] double direction_loss(std::span<const float> direction,
                                    std::span<const RegressionEntry> entries, double normaliser,
                                    std::span<float> grad);

struct CenterLossConfig {
  FocalLossConfig focal{};
  RegressionLossConfig regression{};
  double regression_weight = 0.25;  // CenterPoint's loc weight in total = hm + w * loc
  // total += direction_weight * direction_loss where the model has a direction output
  // (SECOND / OpenPCDet's dir_weight).
  double direction_weight = 0.2;
};

struct CenterLoss {
  double heatmap = 0.0;     // focal loss / max(1, num_peaks)
  double regression = 0.0;  // L1 / max(1, num_box_labels), before regression_weight
  double total = 0.0;       // heatmap + regression_weight * regression
};

// Both losses of one sample against its targets; the gradients are those of `total`.
[[nodiscard]] CenterLoss center_loss(std::span<const float> heatmap_logits,
                                     std::span<const float> regression, const Targets& targets,
                                     const CenterLossConfig& config, std::span<float> grad_heatmap,
                                     std::span<float> grad_regression);

}  // namespace mixsup::train
