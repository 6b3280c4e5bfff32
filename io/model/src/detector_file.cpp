#include "mixsup/model/detector_file.hpp"

#include <exception>
#include <string>
#include <utility>

#include "mixsup/detectors/architecture.hpp"
#include "mixsup/detectors/refine.hpp"
#include "mixsup/model/config_json.hpp"

namespace mixsup::model {
namespace {

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    s += (i == 0 ? "" : ", ") + std::to_string(shape[i]);
  }
  return s + "]";
}

}  // namespace

weights::Error load_frozen_detector(const std::filesystem::path& path, FrozenDetector& out,
                                    weights::LoadOptions options) noexcept {
  try {
    FrozenDetector d;
    // Either family; the header's name must then be the one its config describes.
    const weights::Expectation expect;
    if (weights::Error e = weights::load_weights(path, expect, d.file, options); !e.ok()) {
      return e;
    }
    const std::string where = path.string();
    const std::string& name = d.file.architecture();
    if (name != detectors::kCenterPointPillar && name != detectors::kAnchorPillar &&
        name != detectors::kCenterPointTwoStage && name != detectors::kAnchorTwoStage) {
      return {weights::ErrorCode::architecture_mismatch,
              where + ": architecture \"" + name + "\", expected one of \"" +
                  std::string(detectors::kCenterPointPillar) + "\", \"" +
                  std::string(detectors::kAnchorPillar) + "\", \"" +
                  std::string(detectors::kCenterPointTwoStage) + "\", \"" +
                  std::string(detectors::kAnchorTwoStage) + "\""};
    }
    if (std::string problem =
            config_from_json(d.file.config_json(), d.config, MissingSizePrior::unit_prior);
        !problem.empty()) {
      return {weights::ErrorCode::bad_config, where + ": config: " + problem};
    }
    if (name != detectors::model_name(d.config)) {
      return {weights::ErrorCode::architecture_mismatch,
              where + ": the header says \"" + name + "\" but the config describes \"" +
                  std::string(detectors::model_name(d.config)) + "\""};
    }
    d.graph = detectors::build_graph(d.config);
    std::vector<nn::ParamSpec> needed = d.graph.frozen_params();
    if (d.config.refine.enabled) {  // the second stage's tensors share the file
      for (nn::ParamSpec& p : detectors::build_refine_graph(d.config).frozen_params()) {
        needed.push_back(std::move(p));
      }
    }
    for (const nn::ParamSpec& p : needed) {
      const weights::TensorInfo* t = d.file.find(p.name);
      if (t == nullptr) {
        return {weights::ErrorCode::missing_tensor,
                where + ": no tensor \"" + p.name + "\", which the config's network needs"};
      }
      if (t->shape != p.shape) {
        return {weights::ErrorCode::wrong_shape, where + ": tensor \"" + p.name + "\" is " +
                                                     shape_text(t->shape) + ", the config needs " +
                                                     shape_text(p.shape)};
      }
    }
    out = std::move(d);
    return {};
  } catch (const std::exception& e) {
    return {weights::ErrorCode::invalid_argument, path.string() + ": " + e.what()};
  }
}

}  // namespace mixsup::model
