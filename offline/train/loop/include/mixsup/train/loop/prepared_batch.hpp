#pragma once
// One training batch ready for the GraphTrainer: each sample augmented (its own seeded stream),
// pillarised and assigned; then the samples of each replica concatenated into one set of
// network inputs (pillar indices offset, canvas index = position in the replica).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/detectors/config.hpp"
#include "mixsup/detectors/pillarize.hpp"
#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/train/assign/anchor_assign.hpp"
#include "mixsup/train/assign/assign.hpp"
#include "mixsup/train/assign/augment.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train {

// The head geometry of a detector config (what assignment draws on).
[[nodiscard]] HeadGeometry head_geometry(const detectors::Config& config) noexcept;

// The assignment that trains a detector of this config: its head geometry and size prior (so
// the targets are what its decode_box inverts), with the given min radius per class.
[[nodiscard]] AssignConfig assign_config_for(
    const detectors::Config& config,
    const std::array<std::int32_t, io::kNumObjectClasses>& min_radius) noexcept;

// anchor-pillar's assignment for this config: its anchors, SECOND's and MixSup's thresholds.
[[nodiscard]] AnchorAssignConfig anchor_assign_config_for(const detectors::Config& config);

struct PreparedSample {
  std::vector<float> features;  // kept points x kPointFeatures
  std::vector<std::int32_t> pillar_of_point;
  std::vector<nn::BevCoord> coords;
  detectors::PillarStats stats{};
  Targets targets;               // centerpoint-pillar
  AnchorTargets anchor_targets;  // anchor-pillar
  AugmentReport augment{};
};

// Per-thread memory of prepare_sample (the pillariser's cell map and scratch).
class PrepareScratch {
 public:
  explicit PrepareScratch(const detectors::Config& config);
  [[nodiscard]] detectors::PillarBuffers buffers() noexcept;

 private:
  nn::AlignedBuffer features_;
  std::vector<std::int32_t> pillar_of_point_;
  std::vector<nn::BevCoord> coords_;
  std::vector<std::int32_t> cells_;
  std::vector<float> sums_;
};

// sample is a copy the augmentation may change; `augment` null: no augmentation. The
// assignment is the config's architecture's: assign() into out.targets for centerpoint-pillar,
// assign_anchors() into out.anchor_targets for anchor-pillar.
void prepare_sample(const detectors::Config& config, const AssignConfig& assign_config,
                    const AugmentConfig* augment, const GtDatabase* database, std::uint64_t seed,
                    Sample sample, PrepareScratch& scratch, PreparedSample& out);

// The network inputs of `samples` (one replica) as one batch of canvases.
class ReplicaInputs {
 public:
  void build(std::span<const PreparedSample* const> samples);
  [[nodiscard]] const nn::GraphInputs& inputs() const noexcept { return inputs_; }
  [[nodiscard]] std::size_t batch() const noexcept { return batch_; }

 private:
  nn::AlignedBuffer features_;
  std::vector<std::int32_t> pillar_of_point_;
  std::vector<nn::BevCoord> coords_;
  std::vector<nn::ConstTensor> tensors_;
  nn::GraphInputs inputs_{};
  std::size_t batch_ = 0;
};

}  // namespace mixsup::train
