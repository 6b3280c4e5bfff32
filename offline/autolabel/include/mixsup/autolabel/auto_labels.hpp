#pragma once
// A label set from automatic segments (lifted masks, refined by SAR or not), in the format of
// offline/labels: the segments of a label class become clusters that name no object
// (labels::kNoObject), optionally beside the human boxes that `mixsup labels` would choose for
// the same budget and seed. Costs (labels::LabelSet::cluster_cost): an automatic cluster costs
// nothing; after a simulated human clean-up pass each delivered cluster costs half a human one,
// as the paper counts its rectification (50 % of the burden of the coarse labels).

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/autolabel/lift.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/labels/label_set.hpp"

namespace mixsup::autolabel {

// The simulated clean-up (needs frames with per-point truth, i.e. simulated ones).
enum class CleanUp : std::uint8_t {
  none,             // run (e): the automatic clusters as they are
  false_positives,  // run (e'): clusters that match no true object are removed
  misses,           // run (e''): as (e'), and every missed object gets a human cluster
};
[[nodiscard]] std::optional<CleanUp> parse_clean_up(std::string_view name) noexcept;
[[nodiscard]] std::string_view name(CleanUp clean_up) noexcept;

struct AutoLabelConfig {
  double box_share = 0.0;  // 0: no boxes; else `mixsup labels --mode box_share --share`
  labels::ClusterNoise noise = labels::ClusterNoise::enlarge;  // of the human clusters of misses
  std::uint64_t seed = 0;
  CleanUp clean_up = CleanUp::none;
};

// A cluster is the same object as a true instance when their point IoU is above this and the
// classes agree: panoptic quality's match rule, used by the clean-up.
inline constexpr double kMatchIou = 0.5;
// An automatic cluster with at least this share of its points inside a human box (BEV) is that
// object, which already has its box: it is left out.
inline constexpr double kBoxPointShare = 0.5;

// segments: one per frame. Throws labels::LabelError for a size mismatch, or for a clean-up on
// frames without per-point truth.
[[nodiscard]] labels::LabelSet make_auto_label_set(std::span<const io::Frame> frames,
                                                   std::span<const Segments> segments,
                                                   const AutoLabelConfig& config,
                                                   std::string dataset = {});

// The label-class segments of one frame as clusters (kNoObject), in instance-id order.
[[nodiscard]] std::vector<labels::ClusterLabel> clusters_of(const io::Frame& frame,
                                                            const Segments& segments);

}  // namespace mixsup::autolabel
