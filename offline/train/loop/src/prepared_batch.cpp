#include "mixsup/train/loop/prepared_batch.hpp"

#include <algorithm>

namespace mixsup::train {

HeadGeometry head_geometry(const detectors::Config& config) noexcept {
  return {.x_min = config.grid.x_min,
          .y_min = config.grid.y_min,
          .cell = config.head_cell(),
          .rows = config.head_height(),
          .cols = config.head_width()};
}

AssignConfig assign_config_for(
    const detectors::Config& config,
    const std::array<std::int32_t, io::kNumObjectClasses>& min_radius) noexcept {
  AssignConfig a;
  a.geometry = head_geometry(config);
  a.min_radius = min_radius;
  a.size_prior = config.decode.size_prior;
  return a;
}

AnchorAssignConfig anchor_assign_config_for(const detectors::Config& config) {
  AnchorAssignConfig a;
  a.model = config;
  return a;
}

PrepareScratch::PrepareScratch(const detectors::Config& config) {
  const detectors::PillarBufferSizes s = detectors::pillar_buffer_sizes(config);
  features_ = nn::AlignedBuffer(s.features);
  pillar_of_point_.resize(s.pillar_of_point);
  coords_.resize(s.coords);
  cells_.assign(s.cell_to_pillar, -1);
  sums_.resize(s.pillar_sums);
}

detectors::PillarBuffers PrepareScratch::buffers() noexcept {
  return {features_.span(), pillar_of_point_, coords_, cells_, sums_};
}

void prepare_sample(const detectors::Config& config, const AssignConfig& assign_config,
                    const AugmentConfig* augment_config, const GtDatabase* database,
                    std::uint64_t seed, Sample sample, PrepareScratch& scratch,
                    PreparedSample& out) {
  if (augment_config != nullptr) {
    labels::Rng rng(seed);
    out.augment = augment(*augment_config, database, rng, sample);
  }
  const detectors::PillarBuffers b = scratch.buffers();
  out.stats = detectors::pillarize(config, sample.points, b);
  const auto kept = static_cast<std::size_t>(out.stats.points_kept);
  out.features.assign(
      b.features.begin(),
      b.features.begin() + static_cast<std::ptrdiff_t>(kept * detectors::kPointFeatures));
  out.pillar_of_point.assign(b.pillar_of_point.begin(),
                             b.pillar_of_point.begin() + static_cast<std::ptrdiff_t>(kept));
  out.coords.assign(b.coords.begin(), b.coords.begin() + out.stats.pillars);
  if (config.architecture == detectors::Architecture::anchor_pillar) {
    assign_anchors(sample, anchor_assign_config_for(config), out.anchor_targets);
  } else {
    assign(sample, assign_config, out.targets);
  }
}

void ReplicaInputs::build(std::span<const PreparedSample* const> samples) {
  std::size_t rows = 0;
  std::size_t pillars = 0;
  for (const PreparedSample* s : samples) {
    rows += s->pillar_of_point.size();
    pillars += s->coords.size();
  }
  if (features_.size() < rows * detectors::kPointFeatures) {
    features_ = nn::AlignedBuffer(rows * detectors::kPointFeatures * 5 / 4);
  }
  pillar_of_point_.clear();
  coords_.clear();
  std::size_t row = 0;
  std::int32_t base = 0;
  std::int32_t canvas = 0;
  for (const PreparedSample* s : samples) {
    std::copy(s->features.begin(), s->features.end(),
              features_.data() + row * detectors::kPointFeatures);
    row += s->pillar_of_point.size();
    for (const std::int32_t p : s->pillar_of_point) {
      pillar_of_point_.push_back(p + base);
    }
    for (nn::BevCoord c : s->coords) {
      c.batch = canvas;
      coords_.push_back(c);
    }
    base += static_cast<std::int32_t>(s->coords.size());
    ++canvas;
  }
  tensors_.assign(1, nn::ConstTensor{});
  (void)nn::make_view(
      std::span<const float>(features_.data(), rows * detectors::kPointFeatures),
      nn::Shape::matrix(static_cast<std::ptrdiff_t>(rows), detectors::kPointFeatures), tensors_[0]);
  inputs_ = {.tensors = tensors_,
             .pillar_of_point = pillar_of_point_,
             .coords = coords_,
             .pillars = static_cast<std::ptrdiff_t>(coords_.size()),
             .batch = static_cast<std::ptrdiff_t>(samples.size())};
  batch_ = samples.size();
}

}  // namespace mixsup::train
