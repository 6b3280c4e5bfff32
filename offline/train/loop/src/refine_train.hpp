#pragma once
// The second stage of a two-stage model, trained on the frozen first stage (docs/method.md
// section 4, "Training": stage by stage).
#include <span>
#include <vector>

#include "mixsup/train/graph_export.hpp"
#include "mixsup/train/loop/train_loop.hpp"

namespace mixsup::train::detail {

// Trains the refine graph for options.refine.epochs over the data: per step and sample the
// first stage (`stage1`, its frozen tensors) runs through detectors::Inference exactly as at
// inference, its detections are assigned and sampled (proposal_assign.hpp), pooled, and the
// refine graph steps on the sampled proposals. on_step gets steps numbered after `step_offset`.
// Returns the refine graph's frozen tensors.
[[nodiscard]] std::vector<FrozenTensor> train_refine_stage(const TrainOptions& options,
                                                           const TrainingData& data,
                                                           std::span<const FrozenTensor> stage1,
                                                           std::int64_t step_offset,
                                                           const StepCallback& on_step);

}  // namespace mixsup::train::detail
