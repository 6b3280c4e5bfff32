#pragma once
// SECOND's losses for anchor-pillar with MixSup's normalisers (docs/method.md section 4), with
// their gradients with respect to the head's outputs, for the trainer's backward.
//
// Classification: RetinaNet's sigmoid focal loss on each anchor's logit x, p = sigmoid(x),
//   positive: -alpha (1 - p)^gamma log p,  negative: -(1 - alpha) p^gamma log(1 - p),
// ignored anchors none; summed and divided by max(1, positives), positives of both kinds (box-
// and cluster-matched). Computed from x with softplus in double, as loss.hpp's focal loss.
// Regression: smooth L1 (beta) over SECOND's seven residuals of the box-matched anchors, the
// yaw residual as sin(pred - target) (SECOND's sin difference: a box turned by pi has the same
// footprint, and the direction loss tells the two apart), divided by max(1, box positives).
// Direction: softmax cross-entropy of the two direction logits of the box-matched anchors
// against their box's bin, divided by max(1, box positives).

#include <array>
#include <span>

#include "mixsup/train/assign/anchor_assign.hpp"

namespace mixsup::train {

struct AnchorLossConfig {
  double alpha = 0.25;  // RetinaNet / SECOND
  double gamma = 2.0;
  double beta = 1.0 / 9.0;  // smooth L1's quadratic zone (SECOND's sigma 3)
  std::array<double, detectors::kAnchorResiduals> code_weights = {1, 1, 1, 1, 1, 1, 1};
  double regression_weight = 2.0;  // OpenPCDet's loc_weight for SECOND
  double direction_weight = 0.2;   // OpenPCDet's dir_weight
};

// logits and labels per anchor; grad (same size, or empty) is overwritten with d loss / d x.
// Throws AssignError when the sizes differ.
[[nodiscard]] double anchor_focal_loss(std::span<const float> logits,
                                       std::span<const AnchorLabel> labels, double normaliser,
                                       const AnchorLossConfig& config, std::span<float> grad);

// residuals: the head's [anchors, 7] map; grad (same size, or empty) overwritten, zero except at
// the entries. Throws AssignError for a size mismatch or an entry outside the map.
[[nodiscard]] double anchor_box_loss(std::span<const float> residuals,
                                     std::span<const AnchorRegressionEntry> entries,
                                     double normaliser, const AnchorLossConfig& config,
                                     std::span<float> grad);

// direction: the head's [anchors, 2] logits; grad as anchor_box_loss's.
[[nodiscard]] double anchor_direction_loss(std::span<const float> direction,
                                           std::span<const AnchorRegressionEntry> entries,
                                           double normaliser, std::span<float> grad);

struct AnchorLoss {
  double classification = 0.0;  // / max(1, positives)
  double box = 0.0;             // / max(1, box_positives), before regression_weight
  double direction = 0.0;       // / max(1, box_positives), before direction_weight
  double total = 0.0;           // classification + regression_weight box + direction_weight dir
};

// The three losses of one sample with its own normalisers; the gradients are those of total.
[[nodiscard]] AnchorLoss anchor_loss(std::span<const float> logits,
                                     std::span<const float> residuals,
                                     std::span<const float> direction, const AnchorTargets& targets,
                                     const AnchorLossConfig& config, std::span<float> grad_logits,
                                     std::span<float> grad_residuals,
                                     std::span<float> grad_direction);

}  // namespace mixsup::train
