#include "mixsup/detectors/architecture.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/detectors/refine.hpp"

namespace mixsup::detectors {

nn::Graph build_graph(const Config& config) {
  if (const std::string_view problem = validate(config); !problem.empty()) {
    throw std::invalid_argument(std::string(architecture_name(config.architecture)) +
                                " config: " + std::string(problem));
  }
  const Backbone& b = config.backbone;
  nn::Graph g;
  nn::LayerOptions bn;
  bn.bn_momentum = b.bn_momentum;
  const int points = g.input(std::string(kPointsInput), kPointFeatures);
  const int pfn = g.linear("pfn", points, b.pfn_channels, bn);
  const int pillars = g.pillar_max("pfn.max", pfn);
  int x = g.scatter_to_bev("scatter", pillars, config.grid.height(), config.grid.width());

  std::vector<int> ups;
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string block = "block" + std::to_string(i);
    x = g.conv2d(block + ".0", x, b.channels[i], 3, 2, bn);
    for (int j = 1; j <= b.convs[i]; ++j) {
      x = g.conv2d(block + "." + std::to_string(j), x, b.channels[i], 3, 1, bn);
    }
    // Block i sits at stride 2^(i+1); the head at stride 2.
    const std::string up = "up" + std::to_string(i);
    ups.push_back(i == 0 ? g.conv2d(up, x, b.up_channels, 1, 1, bn)
                         : g.conv_transpose2d(up, x, b.up_channels, 1 << i, bn));
  }
  const int neck = g.concat("neck", ups);
  const int shared = g.conv2d("head.shared", neck, b.head_channels, 3, 1, bn);
  const nn::LayerOptions logits{
      .bias = true, .batch_norm = false, .activation = nn::Activation::none};
  const auto box_features = [&] {
    return b.box_head_channels > 0 ? g.conv2d("head.box", neck, b.box_head_channels, 3, 1, bn)
                                   : shared;
  };
  // A two-stage model's second stage samples the shared features. The copy (a ReLU of
  // ReLU'd features: the same numbers) is declared last so the heads keep their output order.
  const auto bev_features = [&] {
    if (config.refine.enabled) {
      g.mark_output(g.relu(std::string(kBevFeatureOutput), shared));
    }
  };
  if (config.architecture == Architecture::anchor_pillar) {
    // Why one logit per anchor rather than OpenPCDet AnchorHeadSingle's anchors x classes:
    // SECOND's per-class assigner only ever marks an anchor positive for its own class (a car
    // anchor never learns "pedestrian"), so the other classes' channels would only ever see
    // negatives. 1x1 outputs as SECOND's head; the 3x3 shared convolution gives the context.
    nn::LayerOptions cls = logits;
    cls.bias_init = kAnchorPriorBias;
    g.mark_output(g.conv2d(std::string(kAnchorClassOutput), shared, kAnchorsPerCell, 1, 1, cls));
    const int box = box_features();
    g.mark_output(g.conv2d(std::string(kAnchorBoxOutput), box, kAnchorsPerCell * kAnchorResiduals,
                           1, 1, logits));
    g.mark_output(
        g.conv2d(std::string(kAnchorDirectionOutput), box, kAnchorsPerCell * 2, 1, 1, logits));
    bev_features();
    return g;
  }
  // centerpoint-pillar's node order is that of the shipped weights and the golden runs.
  g.mark_output(g.conv2d(std::string(kHeatmapOutput), shared, kNumClasses, 3, 1, logits));
  const int box = box_features();
  g.mark_output(g.conv2d(std::string(kRegressionOutput), box, kRegressionChannels, 3, 1, logits));
  if (b.direction_bins == 2) {
    g.mark_output(g.conv2d(std::string(kDirectionOutput), box, 2, 3, 1, logits));
  }
  bev_features();
  return g;
}

}  // namespace mixsup::detectors
