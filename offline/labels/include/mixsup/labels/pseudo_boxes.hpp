#pragma once
// Self-training's label step (docs/method.md section 6): where a confident prediction of a trained
// detector matches a cluster label of its class, the cluster becomes a pseudo box with the
// prediction's geometry. Human box labels are never touched; the object stays paid for as a
// cluster (annotation_cost counts a pseudo box at the cluster's 0.14).

#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "mixsup/geometry/point.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/labels/label_set.hpp"

namespace mixsup::labels {

struct PseudoBoxConfig {
  float min_score = 0.7F;  // docs/method.md section 6
  // A prediction matches a cluster when at least this share of the cluster's points lies in
  // the predicted box in BEV (a cluster holds ground below its object, so height is not asked).
  float min_point_share = 0.5F;
};

// Throws LabelError naming the bad field.
void validate(const PseudoBoxConfig& config);

struct PseudoBoxReport {
  std::array<std::size_t, io::kNumObjectClasses> clusters{};  // cluster labels before
  std::array<std::size_t, io::kNumObjectClasses> replaced{};  // of them, now pseudo boxes
  std::size_t confident = 0;  // predictions of a label class with score >= min_score
  std::size_t unmatched = 0;  // of them, matching no cluster (a human box, clutter, a miss)

  PseudoBoxReport& operator+=(const PseudoBoxReport& other) noexcept;
};

// One frame, in place. Confident predictions are taken by descending score (ties in input
// order); each takes the remaining cluster of its class with the largest share of points in
// its BEV box if that share reaches min_point_share. A replaced cluster's box label keeps its
// object index and class and is appended after the frame's existing boxes; clusters keep
// their order. points are the frame's points (the clusters' ids index them); predictions are
// in the LiDAR frame, of any type (types without a label class are ignored).
PseudoBoxReport replace_clusters(FrameLabels& labels, std::span<const geometry::Point> points,
                                 std::span<const io::Object> predictions,
                                 const PseudoBoxConfig& config);

// The whole set: predictions[f] belongs to frames[f] and set.frames[f]. Throws LabelError when
// the counts differ or the labels do not fit the frames (check_fits).
[[nodiscard]] LabelSet with_pseudo_boxes(const LabelSet& set, std::span<const io::Frame> frames,
                                         std::span<const std::vector<io::Object>> predictions,
                                         const PseudoBoxConfig& config,
                                         PseudoBoxReport* report = nullptr);

}  // namespace mixsup::labels
