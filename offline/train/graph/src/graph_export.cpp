#include "mixsup/train/graph_export.hpp"

#include <span>

#include "mixsup/weights/fold.hpp"
#include "mixsup/weights/writer.hpp"

namespace mixsup::train {

std::vector<FrozenTensor> frozen_tensors(const GraphTrainer& trainer) {
  std::vector<FrozenTensor> out;
  for (const nn::Node& n : trainer.graph().nodes()) {
    if (!n.has_weights()) {
      continue;
    }
    const GraphParam& w = trainer.param(n.name + ".weight");
    FrozenTensor weight{w.name, w.shape, w.value};
    if (!n.frozen_bias()) {
      out.push_back(std::move(weight));
      continue;
    }
    FrozenTensor bias{n.name + ".bias", {static_cast<std::int64_t>(n.channels)}, {}};
    bias.data.assign(static_cast<std::size_t>(n.channels), 0.0F);
    std::span<const float> bias_in;
    if (n.options.bias) {
      bias_in = trainer.param(n.name + ".bias").value;
    }
    if (n.options.batch_norm) {
      const weights::BatchNormParams bn{
          trainer.param(n.name + ".bn.gamma").value, trainer.param(n.name + ".bn.beta").value,
          trainer.param(n.name + ".bn.mean").value, trainer.param(n.name + ".bn.var").value,
          n.options.bn_epsilon};
      const weights::Error e = weights::fold_batch_norm_into(weight.data, bias_in, bn, bias.data);
      if (!e.ok()) {
        throw ExportError("export: layer '" + n.name + "': " + e.message());
      }
    } else {
      bias.data.assign(bias_in.begin(), bias_in.end());
    }
    out.push_back(std::move(weight));
    out.push_back(std::move(bias));
  }
  return out;
}

void export_frozen(const GraphTrainer& trainer, const std::filesystem::path& path,
                   std::string_view architecture, std::string_view config_json) {
  write_frozen(frozen_tensors(trainer), path, architecture, config_json);
}

void write_frozen(std::span<const FrozenTensor> tensors, const std::filesystem::path& path,
                  std::string_view architecture, std::string_view config_json) {
  std::vector<weights::TensorSource> sources;
  sources.reserve(tensors.size());
  for (const FrozenTensor& t : tensors) {
    sources.push_back({t.name, t.shape, t.data});
  }
  const weights::Error e = weights::write_weights(path, architecture, config_json, sources);
  if (!e.ok()) {
    throw ExportError("export: " + e.message());
  }
}

}  // namespace mixsup::train
