#pragma once
// The centerpoint-pillar network as a graph: PointPillars encoder (linear + batch norm + ReLU on
// decorated points, max per pillar), scatter to the BEV canvas, three stride-2 blocks,
// upsampling of each block to the head's stride, concatenation, a shared 3x3 convolution and
// two output convolutions (heatmap logits per class, regression). The trainer and the runtime
// both execute this one declaration (models/nn/graph.hpp).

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
inline constexpr float kHeatmapPriorBias = -2.19F;  // -log((1 - 0.1) / 0.1)

// Throws std::invalid_argument with validate()'s message for a bad config.
[[nodiscard]] nn::Graph build_graph(const Config& config);

}  // namespace mixsup::detectors
