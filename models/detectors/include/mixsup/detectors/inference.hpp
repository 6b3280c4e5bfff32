#pragma once
// One frame through a frozen pillar detector (either architecture): pillarise, run the
// network, decode (decode() or decode_anchors() by the config's architecture).
// `mixsup detect` and the in-vehicle runtime both run frames through this class, so their
// detections agree by construction (and a test checks it). The caller owns all per-frame
// memory: InferenceStorage below for offline use, the runtime's arena in the vehicle.

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mixsup/detectors/config.hpp"
#include "mixsup/detectors/decode.hpp"
#include "mixsup/detectors/pillarize.hpp"
#include "mixsup/detectors/refine.hpp"
#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/frozen_graph.hpp"
#include "mixsup/nn/graph.hpp"

namespace mixsup::detectors {

struct InferenceBuffers {
  PillarBuffers pillars;             // features 64-byte aligned
  std::span<float> graph_workspace;  // 64-byte aligned
  DecodeScratch decode;
  std::span<Detection> detections;  // post_max
  RoiBuffers roi;                   // two-stage models only (roi_sizes()); empty otherwise
};

struct InferenceResult {
  nn::Status status = nn::Status::ok;
  PillarStats pillars{};
  DecodeResult decode{};
  std::span<const Detection> detections;  // into InferenceBuffers::detections
  int failed_node = -1;                   // the graph node that failed, if the network did
};

class Inference {
 public:
  // Start-up: plans the network at the config's capacity (throws std::invalid_argument for a
  // graph that does not fit the config).
  Inference(const Config& config, nn::Graph graph);

  // Binds the frozen tensors (see nn::FrozenGraph::bind).
  nn::Status bind(const std::function<std::span<const float>(std::string_view)>& lookup,
                  std::string* problem = nullptr);

  [[nodiscard]] const Config& config() const noexcept { return config_; }
  [[nodiscard]] const nn::GraphPlan& graph_plan() const noexcept { return graph_.plan(); }
  [[nodiscard]] PillarBufferSizes pillar_sizes() const noexcept;
  [[nodiscard]] std::size_t graph_workspace_floats() const noexcept;
  [[nodiscard]] DecodeScratchSizes decode_sizes() const noexcept;
  // All zero for a one-stage model.
  [[nodiscard]] RoiBufferSizes roi_sizes() const noexcept;

  // The three stages, for hosts that time them separately; run() does all three. Each checks
  // its buffers; none allocates or throws.
  [[nodiscard]] PillarStats preprocess(std::span<const geometry::Point> points,
                                       const InferenceBuffers& buffers) noexcept;
  [[nodiscard]] nn::Status network(const PillarStats& pillars,
                                   const InferenceBuffers& buffers) noexcept;
  // One-stage: decode. Two-stage: propose, then refine the best refine.proposals of them.
  [[nodiscard]] DecodeResult postprocess(const InferenceBuffers& buffers) noexcept;
  // The first stage's detections into buffers.detections (decode / decode_anchors).
  [[nodiscard]] DecodeResult propose(const InferenceBuffers& buffers) noexcept;
  // Two-stage only: pools `proposals` (at most refine.proposals; the trainer's own choice or
  // propose()'s best) from the last network() call's map and points into buffers.roi.
  [[nodiscard]] RoiPoolResult pool(std::span<const Detection> proposals,
                                   const InferenceBuffers& buffers) noexcept;
  // Two-stage only: the second stage over what pool() left in buffers.roi; the refined
  // detections into buffers.detections, best first.
  [[nodiscard]] DecodeResult refine(const RoiPoolResult& pooled,
                                    const InferenceBuffers& buffers) noexcept;

  [[nodiscard]] InferenceResult run(std::span<const geometry::Point> points,
                                    const InferenceBuffers& buffers) noexcept;

  // The raw head outputs of the last network() call (logits {1,h,w,3}, regression {1,h,w,8});
  // for anchor-pillar its class logits, residuals and direction logits (architecture.hpp).
  [[nodiscard]] nn::ConstTensor heatmap() const noexcept;
  [[nodiscard]] nn::ConstTensor regression() const noexcept;
  // {1,h,w,2} direction logits, or empty when the model has no direction output.
  [[nodiscard]] nn::ConstTensor direction() const noexcept;
  [[nodiscard]] int failed_node() const noexcept { return graph_.failed_node(); }
  // Two-stage only: {1, head_h, head_w, head_channels}, the map pool() samples; else empty.
  [[nodiscard]] nn::ConstTensor bev_features() const noexcept;
  // The second stage's graph (two-stage models), for its plan and its tensors' names.
  [[nodiscard]] const nn::FrozenGraph* refine_graph() const noexcept {
    return refine_ ? &*refine_ : nullptr;
  }

 private:
  Config config_;
  nn::FrozenGraph graph_;
  std::size_t heatmap_index_ = 0;
  std::size_t regression_index_ = 1;
  std::size_t direction_index_ = 0;  // meaningful when the config's direction_bins == 2
  std::optional<nn::FrozenGraph> refine_;
  std::size_t bev_index_ = 0;
  std::int32_t points_kept_ = 0;  // of the last network() call: the rows pool() reads
};

// Heap-owned buffers of the sizes an Inference needs (offline tools and tests).
class InferenceStorage {
 public:
  explicit InferenceStorage(const Inference& inference);
  [[nodiscard]] InferenceBuffers buffers() noexcept;

 private:
  nn::AlignedBuffer features_;
  std::vector<std::int32_t> pillar_of_point_;
  std::vector<nn::BevCoord> coords_;
  std::vector<std::int32_t> cells_;
  std::vector<float> sums_;
  nn::AlignedBuffer workspace_;
  std::vector<float> logits_;
  std::vector<std::int32_t> classes_, pixels_, order_, nms_order_, keep_;
  std::vector<geometry::Box> boxes_;
  std::vector<float> scores_;
  std::vector<geometry::BevFootprint> footprints_;
  std::vector<Detection> detections_;
  std::vector<Detection> proposals_;
  nn::AlignedBuffer roi_grid_, roi_points_, roi_workspace_;
  std::vector<std::int32_t> point_roi_, counts_, seen_;
  std::vector<std::uint64_t> cell_mask_;
};

}  // namespace mixsup::detectors
