#include "mixsup/detectors/inference.hpp"

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "mixsup/detectors/anchor_decode.hpp"
#include "mixsup/detectors/architecture.hpp"

namespace mixsup::detectors {
namespace {

nn::GraphCapacity capacity_of(const Config& config) {
  nn::GraphCapacity c;
  c.points = config.capacity.max_points;
  c.pillars = config.capacity.max_pillars;
  c.batch = 1;
  return c;
}

std::size_t output_index(const nn::Graph& graph, std::string_view name) {
  const std::vector<int> outputs = graph.outputs();
  const int id = graph.find(name);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (outputs[i] == id) {
      return i;
    }
  }
  throw std::invalid_argument("the detector graph has no output \"" + std::string(name) + "\"");
}

}  // namespace

Inference::Inference(const Config& config, nn::Graph graph)
    : config_(config), graph_(std::move(graph), capacity_of(config)) {
  if (config_.refine.enabled) {
    bev_index_ = output_index(graph_.graph(), kBevFeatureOutput);
    refine_.emplace(build_refine_graph(config_), refine_capacity(config_));
  }
  if (config_.architecture == Architecture::anchor_pillar) {
    heatmap_index_ = output_index(graph_.graph(), kAnchorClassOutput);
    regression_index_ = output_index(graph_.graph(), kAnchorBoxOutput);
    direction_index_ = output_index(graph_.graph(), kAnchorDirectionOutput);
    return;
  }
  heatmap_index_ = output_index(graph_.graph(), kHeatmapOutput);
  regression_index_ = output_index(graph_.graph(), kRegressionOutput);
  if (config_.backbone.direction_bins == 2) {
    direction_index_ = output_index(graph_.graph(), kDirectionOutput);
  }
}

nn::Status Inference::bind(const std::function<std::span<const float>(std::string_view)>& lookup,
                           std::string* problem) {
  const nn::Status s = graph_.bind(lookup, problem);
  if (s != nn::Status::ok || !refine_) {
    return s;
  }
  return refine_->bind(lookup, problem);
}

RoiBufferSizes Inference::roi_sizes() const noexcept {
  return roi_buffer_sizes(config_, refine_ ? refine_->plan().total_floats() : 0);
}

nn::ConstTensor Inference::bev_features() const noexcept {
  const auto out = graph_.outputs();
  return refine_ && out.size() > bev_index_ ? out[bev_index_] : nn::ConstTensor{};
}

PillarBufferSizes Inference::pillar_sizes() const noexcept {
  return pillar_buffer_sizes(config_);
}
std::size_t Inference::graph_workspace_floats() const noexcept {
  return graph_.plan().total_floats();
}
DecodeScratchSizes Inference::decode_sizes() const noexcept {
  return decode_scratch_sizes(config_);
}

PillarStats Inference::preprocess(std::span<const geometry::Point> points,
                                  const InferenceBuffers& buffers) noexcept {
  return pillarize(config_, points, buffers.pillars);
}

nn::Status Inference::network(const PillarStats& pillars,
                              const InferenceBuffers& buffers) noexcept {
  nn::ConstTensor features;
  const auto rows = static_cast<std::size_t>(pillars.points_kept);
  const nn::Status s =
      nn::make_view(std::span<const float>(buffers.pillars.features.data(), rows * kPointFeatures),
                    nn::Shape::matrix(pillars.points_kept, kPointFeatures), features);
  if (s != nn::Status::ok) {
    return s;
  }
  points_kept_ = pillars.points_kept;
  const nn::ConstTensor inputs[] = {features};
  const nn::GraphInputs in{
      .tensors = inputs,
      .pillar_of_point =
          std::span<const std::int32_t>(buffers.pillars.pillar_of_point.data(), rows),
      .coords = std::span<const nn::BevCoord>(buffers.pillars.coords.data(),
                                              static_cast<std::size_t>(pillars.pillars)),
      .pillars = pillars.pillars,
  };
  return graph_.run(in, buffers.graph_workspace);
}

nn::ConstTensor Inference::heatmap() const noexcept {
  const auto out = graph_.outputs();
  return out.size() > heatmap_index_ ? out[heatmap_index_] : nn::ConstTensor{};
}
nn::ConstTensor Inference::regression() const noexcept {
  const auto out = graph_.outputs();
  return out.size() > regression_index_ ? out[regression_index_] : nn::ConstTensor{};
}

nn::ConstTensor Inference::direction() const noexcept {
  const auto out = graph_.outputs();
  return config_.backbone.direction_bins == 2 && out.size() > direction_index_
             ? out[direction_index_]
             : nn::ConstTensor{};
}

DecodeResult Inference::postprocess(const InferenceBuffers& buffers) noexcept {
  DecodeResult r = propose(buffers);
  if (!refine_ || r.status != nn::Status::ok) {
    return r;
  }
  const std::size_t k = std::min(r.count, static_cast<std::size_t>(config_.refine.proposals));
  const RoiPoolResult pooled =
      pool(std::span<const Detection>(buffers.detections.data(), k), buffers);
  const DecodeResult refined = refine(pooled, buffers);
  r.status = refined.status;
  r.count = refined.count;
  return r;
}

RoiPoolResult Inference::pool(std::span<const Detection> proposals,
                              const InferenceBuffers& buffers) noexcept {
  if (!refine_) {
    return {.status = nn::Status::invalid_argument};
  }
  const auto rows = static_cast<std::size_t>(points_kept_);
  return pool_rois(config_, bev_features(), proposals,
                   std::span<const float>(buffers.pillars.features.data(), rows * kPointFeatures),
                   kPointFeatures, buffers.roi);
}

DecodeResult Inference::refine(const RoiPoolResult& pooled,
                               const InferenceBuffers& buffers) noexcept {
  DecodeResult r;
  if (!refine_ || pooled.status != nn::Status::ok) {
    r.status = refine_ ? pooled.status : nn::Status::invalid_argument;
    return r;
  }
  if (pooled.proposals == 0) {
    return r;
  }
  const RoiBuffers& b = buffers.roi;
  const std::ptrdiff_t k = pooled.proposals;
  const auto k_size = static_cast<std::size_t>(k);
  const auto rows = static_cast<std::size_t>(pooled.points);
  nn::ConstTensor grid;
  nn::ConstTensor points;
  const std::size_t per_roi = roi_grid_features(config_);
  r.status = nn::make_view(std::span<const float>(b.grid.data(), k_size * per_roi),
                           nn::Shape::matrix(k, static_cast<std::ptrdiff_t>(per_roi)), grid);
  if (r.status == nn::Status::ok) {
    r.status = nn::make_view(std::span<const float>(b.points.data(), rows * kRoiPointFeatures),
                             nn::Shape::matrix(pooled.points, kRoiPointFeatures), points);
  }
  if (r.status != nn::Status::ok) {
    return r;
  }
  const nn::ConstTensor inputs[] = {grid, points};
  const nn::GraphInputs in{
      .tensors = inputs,
      .pillar_of_point = std::span<const std::int32_t>(b.point_roi.data(), rows),
      .coords = {},
      .pillars = k,
  };
  r.status = refine_->run(in, b.workspace);
  if (r.status != nn::Status::ok) {
    return r;
  }
  const auto out = refine_->outputs();
  r.count = refine_detections(std::span<const Detection>(b.proposals.data(), k_size), out[0].span(),
                              out[1].span(), buffers.detections);
  r.candidates = k_size;
  return r;
}

DecodeResult Inference::propose(const InferenceBuffers& buffers) noexcept {
  if (config_.architecture == Architecture::anchor_pillar) {
    return decode_anchors(config_, heatmap(), regression(), direction(), buffers.decode,
                          buffers.detections);
  }
  return decode(config_, heatmap(), regression(), direction(), buffers.decode, buffers.detections);
}

InferenceResult Inference::run(std::span<const geometry::Point> points,
                               const InferenceBuffers& buffers) noexcept {
  InferenceResult r;
  r.pillars = preprocess(points, buffers);
  r.status = network(r.pillars, buffers);
  if (r.status != nn::Status::ok) {
    r.failed_node = failed_node();
    return r;
  }
  r.decode = postprocess(buffers);
  r.status = r.decode.status;
  r.detections = std::span<const Detection>(buffers.detections.data(), r.decode.count);
  return r;
}

InferenceStorage::InferenceStorage(const Inference& inference)
    : features_(inference.pillar_sizes().features),
      pillar_of_point_(inference.pillar_sizes().pillar_of_point),
      coords_(inference.pillar_sizes().coords),
      cells_(inference.pillar_sizes().cell_to_pillar, -1),
      sums_(inference.pillar_sizes().pillar_sums),
      workspace_(inference.graph_workspace_floats()),
      detections_(static_cast<std::size_t>(inference.config().decode.post_max)),
      proposals_(inference.roi_sizes().proposals),
      roi_grid_(inference.roi_sizes().grid),
      roi_points_(inference.roi_sizes().points),
      roi_workspace_(inference.roi_sizes().workspace),
      point_roi_(inference.roi_sizes().point_roi),
      counts_(inference.roi_sizes().counts),
      seen_(inference.roi_sizes().seen),
      cell_mask_(inference.roi_sizes().cell_mask, 0) {
  const std::size_t n = inference.decode_sizes().candidates;
  for (auto* v : {&classes_, &pixels_, &order_, &nms_order_, &keep_}) {
    v->resize(n);
  }
  logits_.resize(n);
  scores_.resize(n);
  boxes_.resize(n);
  footprints_.resize(n);
}

InferenceBuffers InferenceStorage::buffers() noexcept {
  return {
      .pillars = {features_.span(), pillar_of_point_, coords_, cells_, sums_},
      .graph_workspace = workspace_.span(),
      .decode = {logits_, classes_, pixels_, order_, boxes_, scores_, nms_order_, keep_,
                 footprints_},
      .detections = detections_,
      .roi = {proposals_, roi_grid_.span(), roi_points_.span(), point_roi_, counts_, seen_,
              cell_mask_, roi_workspace_.span()},
  };
}

}  // namespace mixsup::detectors
