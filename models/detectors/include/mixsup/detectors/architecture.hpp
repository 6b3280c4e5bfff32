#pragma once
// The pillar networks as graphs. centerpoint-pillar: PointPillars encoder (linear + batch norm +
// ReLU on decorated points, max per pillar), scatter to the BEV canvas, three stride-2 blocks,
// upsampling of each block to the head's stride, concatenation, a shared 3x3 convolution and
// two output convolutions (heatmap logits per class, regression). The trainer and the runtime
// both execute this one declaration (models/nn/graph.hpp). anchor-pillar: the same encoder,
// backbone and shared convolution, then three 1x1 output convolutions per anchor (anchors.hpp):
// class logits, SECOND's residuals and direction logits.

#include <string_view>

#include "mixsup/detectors/config.hpp"
#include "mixsup/nn/graph.hpp"

namespace mixsup::detectors {

// Node names the trainer, the exporter and the runtime refer to.
inline constexpr std::string_view kPointsInput = "points";
inline constexpr std::string_view kHeatmapOutput = "head.heatmap";
inline constexpr std::string_view kRegressionOutput = "head.regression";
// Present when Backbone::direction_bins is 2: {1, head_h, head_w, 2} logits.
inline constexpr std::string_view kDirectionOutput = "head.direction";

// anchor-pillar's outputs, in this order: {1, head_h, head_w, kAnchorsPerCell} class logits,
// {.., kAnchorsPerCell * kAnchorResiduals} residuals, {.., kAnchorsPerCell * 2} direction logits.
// Names of their own, so a weights file of one family never binds to the other's graph.
inline constexpr std::string_view kAnchorClassOutput = "head.anchor_cls";
inline constexpr std::string_view kAnchorBoxOutput = "head.anchor_box";
inline constexpr std::string_view kAnchorDirectionOutput = "head.anchor_dir";
// RetinaNet's / OpenPCDet's prior 0.01: -log((1 - 0.01) / 0.01). Six anchors a cell, nearly all
// background, start near the focal loss's calibrated rate instead of a heatmap peak's 0.1.
inline constexpr float kAnchorPriorBias = -4.59512F;

// Throws std::invalid_argument with validate()'s message for a bad config.
[[nodiscard]] nn::Graph build_graph(const Config& config);

}  // namespace mixsup::detectors
