#pragma once
// The second stage of the two-stage models (Config::refine): the first stage's best K detections
// are proposals; each is pooled from the first stage's BEV feature map and from the frame's
// points inside it, and a small network gives a confidence logit and SECOND's 7 residuals
// (anchors.hpp) of the refined box against the proposal.
//
// RoI pooling (pool_rois), per proposal, over its box scaled by refine.region_scale:
// - grid: a grid x grid lattice of points evenly over the box's bird's-eye rectangle (cell
//   centres, the box's own axes), each bilinearly sampled from the BEV map (zero outside), as
//   CenterPoint's two-stage variant samples its map; features [(i * grid + j) * C + c], i along
//   the length, j along the width;
// - points: the frame's points inside the 3D box, at most refine.max_points (more are
//   subsampled evenly in point order), each as kRoiPointFeatures numbers: its offsets to the box
//   centre in the box's axes in metres (u, v, t), the same over the box's l, w, h, and its
//   intensity. The refine graph encodes them (linear + ReLU) and max-pools them per proposal
//   (nn::pillar_max with the proposal as the "pillar"): PV-RCNN's RoI grid pooling in spirit.
//
// The refine graph (build_refine_graph) is an nn::Graph like the first stage's, so the trainer
// trains it and the runtime runs it frozen with the same kernels. Nothing here allocates per
// frame; the buffers are sized by K and the point cap (RoiBufferSizes).

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "mixsup/detectors/config.hpp"
#include "mixsup/detectors/decode.hpp"
#include "mixsup/nn/frozen_graph.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::detectors {

// The first stage's map the grid samples: an output of the stage-1 graph of a two-stage model
// (the shared head convolution's features), {1, head_h, head_w, backbone.head_channels}.
inline constexpr std::string_view kBevFeatureOutput = "roi.bev";
inline constexpr std::string_view kRoiGridInput = "roi.grid";
inline constexpr std::string_view kRoiPointsInput = "roi.points";
inline constexpr std::string_view kRoiScoreOutput = "roi.score";  // {K, 1, 1, 1} logits
inline constexpr std::string_view kRoiBoxOutput = "roi.box";      // {K, 1, 1, 7} residuals
inline constexpr int kRoiPointFeatures = 7;

// Throws std::invalid_argument for a config without refine.enabled or otherwise invalid.
[[nodiscard]] nn::Graph build_refine_graph(const Config& config);
// The refine graph's capacity: K proposal rows, K * max_points point rows.
[[nodiscard]] nn::GraphCapacity refine_capacity(const Config& config);
[[nodiscard]] std::size_t roi_grid_features(const Config& config) noexcept;

struct RoiBuffers {
  std::span<Detection> proposals;      // K
  std::span<float> grid;               // K * roi_grid_features, 64-byte aligned
  std::span<float> points;             // K * max_points * kRoiPointFeatures, 64-byte aligned
  std::span<std::int32_t> point_roi;   // K * max_points: the proposal of each point row
  std::span<std::int32_t> counts;      // K: points inside each region
  std::span<std::int32_t> seen;        // K: scratch of the subsampling
  std::span<std::uint64_t> cell_mask;  // head cells * ceil(K / 64): proposals reaching a cell
  std::span<float> workspace;          // the refine graph's, 64-byte aligned
};

struct RoiBufferSizes {
  std::size_t proposals = 0;
  std::size_t grid = 0;
  std::size_t points = 0;
  std::size_t point_roi = 0;
  std::size_t counts = 0;
  std::size_t seen = 0;
  std::size_t cell_mask = 0;
  std::size_t workspace = 0;
};
// workspace_floats: the refine FrozenGraph's plan().total_floats() (0 where none is run).
[[nodiscard]] RoiBufferSizes roi_buffer_sizes(const Config& config,
                                              std::size_t workspace_floats) noexcept;

struct RoiPoolResult {
  nn::Status status = nn::Status::ok;
  std::int32_t proposals = 0;  // pooled (the input's count, at most K)
  std::int32_t points = 0;     // point rows written
};

// The proposals' regions: each box with l, w, h times refine.region_scale.
[[nodiscard]] geometry::Box roi_region(const Config& config, const geometry::Box& box) noexcept;

// Pools `proposals` (at most K; copied to buffers.proposals first unless they already are that
// span) from `bev` ({1, head_h, head_w, C}) and the points, `stride` floats a point with x, y, z,
// intensity first (the pillariser's rows: stride kPointFeatures). Fills buffers.grid,
// .points, .point_roi and .counts; leaves .cell_mask all zero as it found it.
[[nodiscard]] RoiPoolResult pool_rois(const Config& config, nn::ConstTensor bev,
                                      std::span<const Detection> proposals,
                                      std::span<const float> points, std::size_t stride,
                                      const RoiBuffers& buffers) noexcept;

// The refined detections: proposal k's box decoded from its residuals (decode_residuals), its
// class the proposal's, its score sqrt(proposal score * sigmoid(logit)) (CenterPoint's two-stage
// score), sorted best first (ties by proposal order). out holds at least proposals.size().
[[nodiscard]] std::size_t refine_detections(std::span<const Detection> proposals,
                                            std::span<const float> score_logits,
                                            std::span<const float> residuals,
                                            std::span<Detection> out) noexcept;

}  // namespace mixsup::detectors
