#pragma once
// Label assignment of the two-stage models' second stage (docs/method.md section 4): MixSup's
// rules for proposals.
//
// A proposal (a first-stage detection) meets the labels of its own class only. Its box IoU is
// the best rotated 3D IoU with a box label; its cluster IoU the best box-cluster IoU with a
// cluster label, |P(R) n C| / (|P(R)| + |C| - |P(R) n C|), P(R) every point of the frame inside
// the proposal's rotated 3D box (closed, ground included), C the cluster's points. Its IoU is
// the larger of the two. The confidence target is a soft one from that IoU, 0 at soft_low rising
// linearly to 1 at soft_high, for proposals of either kind: cluster-matched proposals get this
// target only. Box regression (SECOND's residuals of the box label against the proposal) only
// where the box IoU is above regression_iou.
//
// Training samples a fixed number of proposals a frame: up to positive_share of them
// foreground (IoU >= regression_iou, by either kind), the rest background, seeded.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/detectors/anchors.hpp"
#include "mixsup/detectors/config.hpp"
#include "mixsup/detectors/decode.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train {

struct ProposalAssignConfig {
  float regression_iou = detectors::kRefineRegressionIou;
  float soft_low = detectors::kRefineSoftLow;
  float soft_high = detectors::kRefineSoftHigh;
  int samples = 64;  // proposals a frame trains on (fewer when the first stage gave fewer)
  float positive_share = 0.5F;
};
// Throws AssignError for thresholds outside [0, 1], soft_low >= soft_high, samples < 1 or a
// share outside [0, 1].
void validate(const ProposalAssignConfig& config);

// |P(R) n C| / (|P(R)| + |C| - |P(R) n C|) over `points`, R the rotated 3D box (closed),
// C the points `cluster` names (indices into points; out-of-range ids count in |C| only).
// 0 when both sets are empty.
[[nodiscard]] float box_cluster_iou_3d(std::span<const geometry::Point> points,
                                       const geometry::Box& region,
                                       std::span<const std::uint32_t> cluster) noexcept;

// 0 at or below low, 1 at or above high, linear between.
[[nodiscard]] float soft_target(float iou, float low, float high) noexcept;

enum class ProposalMatch : std::int8_t { none, box, cluster };

struct ProposalTarget {
  float box_iou = 0.0F;      // best 3D IoU with a box label of the proposal's class
  float cluster_iou = 0.0F;  // best box-cluster IoU with a cluster of its class
  float iou = 0.0F;          // the larger
  ProposalMatch match = ProposalMatch::none;  // which kind gave `iou` (none when it is 0)
  float score = 0.0F;                         // the confidence target, soft_target(iou)
  bool regress = false;                       // box_iou > regression_iou
  std::int32_t box = -1;                   // the box label of box_iou (Sample::boxes), -1 without
  detectors::AnchorResiduals residuals{};  // to that box, where regress
};

// One target per proposal. Throws AssignError for an invalid config.
[[nodiscard]] std::vector<ProposalTarget> assign_proposals(
    const Sample& sample, std::span<const detectors::Detection> proposals,
    const ProposalAssignConfig& config);

// The proposals a step trains on (indices, ascending): foreground first up to
// round(positive_share * samples), then background, then more foreground if background ran
// short; each group drawn without replacement from a stream of `seed`.
[[nodiscard]] std::vector<std::uint32_t> sample_proposals(std::span<const ProposalTarget> targets,
                                                          const ProposalAssignConfig& config,
                                                          std::uint64_t seed);

}  // namespace mixsup::train
