#pragma once
// Export: a trained graph -> its frozen tensors (batch norm folded into the layer before it with
// weights::fold_batch_norm_into, the folded shift becoming the layer's bias) -> a weights file
// that nn::FrozenGraph binds (graph.frozen_params() names and shapes).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/train/error.hpp"
#include "mixsup/train/graph_trainer.hpp"

namespace mixsup::train {

struct FrozenTensor {
  std::string name;
  std::vector<std::int64_t> shape;
  std::vector<float> data;
};

class ExportError : public TrainError {
 public:
  using TrainError::TrainError;
};

// In graph().frozen_params() order. Throws ExportError when folding refuses (e.g. a negative
// running variance).
[[nodiscard]] std::vector<FrozenTensor> frozen_tensors(const GraphTrainer& trainer);

// frozen_tensors, then weights::write_weights(path, architecture, config_json, ...). Throws
// ExportError with the writer's message (it names the file and the fault).
void export_frozen(const GraphTrainer& trainer, const std::filesystem::path& path,
                   std::string_view architecture, std::string_view config_json);
// The same for tensors gathered from several trainers (a two-stage model's two graphs).
void write_frozen(std::span<const FrozenTensor> tensors, const std::filesystem::path& path,
                  std::string_view architecture, std::string_view config_json);

}  // namespace mixsup::train
