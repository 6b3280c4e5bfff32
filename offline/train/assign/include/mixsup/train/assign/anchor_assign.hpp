#pragma once
// Label assignment for anchor-pillar (docs/method.md section 4): SECOND's assignment of box
// labels to anchors, and MixSup's assignment of cluster labels by box-cluster IoU.
//
// Box labels (SECOND / OpenPCDet's AxisAlignedTargetAssigner, per class: an anchor only ever
// meets labels of its own class): the overlap is geometry::iou_bev_nearest, the box's yaw
// snapped to 0 or 90 degrees against the axis-aligned anchor, as SECOND matches (the anchors
// are axis-aligned, so this is the exact IoU for every box that is). An anchor is positive at
// or above `matched`, negative below `unmatched`, ignored between; each box also makes its best
// anchors positive (all that tie at its maximum, if that is > 0), so every labelled object in
// reach has one.
//
// Cluster labels: box-cluster IoU |P(R) n C| / (|P(R)| + |C| - |P(R) n C|), P(R) every finite
// point of the frame inside the anchor's axis-aligned BEV rectangle [x - l/2, x + l/2) x [y -
// w/2, y + w/2) (l, w swapped for the turned anchor), ground included, no height test; C the
// cluster's points. At or above `cluster_positive` the anchor is positive, from
// `cluster_negative` up to that it is ignored, and that wins over the box result for
// classification; below `cluster_negative` the cluster has no say. Regression and direction
// come from box-matched anchors only (also where a cluster made one ignored).

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mixsup/detectors/anchors.hpp"
#include "mixsup/detectors/config.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train {

struct AnchorAssignConfig {
  // The anchors (grid, head, decode.size_prior, sensor.mount_height); anchor-pillar's config.
  detectors::Config model{};
  std::array<float, io::kNumObjectClasses> matched = detectors::kAnchorMatched;
  std::array<float, io::kNumObjectClasses> unmatched = detectors::kAnchorUnmatched;
  std::array<float, io::kNumObjectClasses> cluster_positive = detectors::kClusterPositive;
  std::array<float, io::kNumObjectClasses> cluster_negative = detectors::kClusterNegative;
};

// Throws AssignError for an invalid model config or thresholds outside [0, 1] or in the wrong
// order (unmatched > matched, cluster_negative > cluster_positive).
void validate(const AnchorAssignConfig& config);

enum class AnchorLabel : std::int8_t { ignore = -1, negative = 0, positive = 1 };

// One box-matched positive anchor: its index (cell * kAnchorsPerCell + anchor), SECOND's
// residuals to its box and the box's direction bin (detectors::direction_bin of its yaw).
struct AnchorRegressionEntry {
  std::uint32_t anchor = 0;
  io::ObjectClass cls = io::ObjectClass::car;
  detectors::AnchorResiduals target{};
  std::int32_t direction = 0;
};

struct AnchorTargets {
  std::vector<AnchorLabel> labels;             // per anchor: the classification target
  std::vector<float> box_iou;                  // per anchor: its best box IoU (0 without boxes)
  std::vector<float> cluster_iou;              // per anchor: its best box-cluster IoU
  std::vector<AnchorRegressionEntry> entries;  // box-matched positives, by anchor index
  std::size_t positives = 0;                   // labels == positive: the classification normaliser
  std::size_t cluster_positives = 0;           // of those, made positive by a cluster
  std::size_t negatives = 0;
  // Box-matched positives (= entries.size()): the regression and direction normaliser.
  std::size_t box_positives = 0;
  std::size_t unmatched_boxes = 0;     // boxes no anchor overlaps
  std::size_t unmatched_clusters = 0;  // clusters that made no anchor positive
};

// The targets of one sample. Throws AssignError for an invalid config or box.
[[nodiscard]] AnchorTargets assign_anchors(const Sample& sample, const AnchorAssignConfig& config);
// The same, reusing out's buffers.
void assign_anchors(const Sample& sample, const AnchorAssignConfig& config, AnchorTargets& out);

}  // namespace mixsup::train
