#pragma once
// A mixed-grained label set: per frame, box labels for some objects and cluster labels for
// others, made from ground truth by a budget and a coarse-label noise (docs/method.md section 2).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/io/frame.hpp"
#include "mixsup/labels/cluster.hpp"
#include "mixsup/labels/noise.hpp"
#include "mixsup/labels/three_click.hpp"

namespace mixsup::labels {

// Measured human cost of a cluster label relative to a box label.
inline constexpr double kClusterCost = 0.14;

enum class BudgetMode : std::uint8_t {
  box_share,     // boxes for a share of objects, clusters for all others (MixSup)
  frame_share,   // all boxes of a share of frames, nothing else (the 10 %-frames baseline)
  all_boxes,     // every object a box (full supervision)
  all_clusters,  // every object a cluster (to measure a noise; semantics only)
};
[[nodiscard]] std::string_view name(BudgetMode mode) noexcept;
[[nodiscard]] std::optional<BudgetMode> parse_budget_mode(std::string_view name) noexcept;

struct LabelConfig {
  BudgetMode mode = BudgetMode::box_share;
  double share = 0.1;  // box_share: of objects; frame_share: of frames
  // box_share only: a higher share for a rare class, indexed by io::ObjectClass.
  std::array<std::optional<double>, io::kNumObjectClasses> boost{};
  ClusterNoise noise = ClusterNoise::enlarge;
  ClickNoise clicks{};  // used by ClusterNoise::clicks
  std::uint64_t seed = 0;

  friend bool operator==(const LabelConfig&, const LabelConfig&) = default;
};

// Throws LabelError naming the bad field.
void validate(const LabelConfig& config);

struct FrameLabels {
  std::string frame_id;
  std::uint32_t num_objects = 0;    // labellable objects (budget.hpp): this frame's share of N
  std::uint32_t skipped_empty = 0;  // label-class objects with no point: never labelled
  // Objects meant to be clusters whose noisy region held no point (object indices, ascending);
  // they stay unlabelled but count in N and score IoU 0 in noise_miou.
  std::vector<std::uint32_t> dropped_clusters;
  std::vector<BoxLabel> boxes;
  std::vector<ClusterLabel> clusters;
};

struct LabelSet {
  std::string dataset;  // where the frames came from, as the user named it
  LabelConfig config;
  std::vector<FrameLabels> frames;  // one per input frame, in order
  // What one cluster label of this set cost, relative to a box: kClusterCost for clusters drawn
  // by people; less for automatic clusters (offline/autolabel: 0, or half a human cluster after
  // a human clean-up pass).
  double cluster_cost = kClusterCost;

  [[nodiscard]] std::size_t num_boxes() const noexcept;         // human and pseudo boxes
  [[nodiscard]] std::size_t num_pseudo_boxes() const noexcept;  // of them, self-training's
  [[nodiscard]] std::size_t num_clusters() const noexcept;
  [[nodiscard]] std::size_t num_objects() const noexcept;  // N_total
};

// Deterministic in (frames, config): the same inputs give the same labels on every platform.
[[nodiscard]] LabelSet make_label_set(std::span<const io::Frame> frames, const LabelConfig& config,
                                      std::string dataset = {});

// (N_box + cluster_cost * N_cluster) / N_total; 0 for a set without objects. For a set, a
// pseudo box costs what its cluster cost: N_box counts human boxes only, N_cluster includes
// pseudo boxes, cluster_cost is the set's.
[[nodiscard]] double annotation_cost(std::size_t num_boxes, std::size_t num_clusters,
                                     std::size_t num_objects, double cluster_cost = kClusterCost);
[[nodiscard]] double annotation_cost(const LabelSet& set);

// Throws LabelError unless set labels these frames: same count and ids, object indices in range
// and of the labelled class (but kNoObject of an automatic cluster, or of a label drawn where
// there is no ground truth), point ids in range.
void check_fits(std::span<const io::Frame> frames, const LabelSet& set);

// Point IoU of the clusters against the true instances (truth.hpp): per cluster
// |C ∩ I| / |C ∪ I|. Dropped clusters count as IoU 0, so a noise cannot look better by missing.
// Automatic clusters (kNoObject) name no instance and are not scored here (offline/eval's
// panoptic quality scores them).
struct NoiseReport {
  std::size_t clusters = 0;  // clusters scored, dropped ones included
  std::size_t dropped = 0;
  double mean_iou = 0.0;  // 0 when there is no cluster
  double min_iou = 0.0;
  std::array<std::size_t, io::kNumObjectClasses> class_clusters{};
  std::array<double, io::kNumObjectClasses> class_mean_iou{};
};
[[nodiscard]] NoiseReport noise_miou(std::span<const io::Frame> frames, const LabelSet& set);

}  // namespace mixsup::labels
