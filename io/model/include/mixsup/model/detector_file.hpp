#pragma once
// A frozen pillar detector (centerpoint-pillar or anchor-pillar): loads a weights file, checks
// that its architecture name is one of them and the one its config describes, reads
// its config, rebuilds the graph and checks that the file holds every frozen tensor of that
// graph with its shape. The runtime and `mixsup detect` both start here.

#include <filesystem>
#include <memory>

#include "mixsup/detectors/config.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/weights/reader.hpp"

namespace mixsup::model {

struct FrozenDetector {
  detectors::Config config{};
  nn::Graph graph;
  weights::WeightsFile file;
};

// Errors as values (start-up code of the runtime): architecture_mismatch for an unknown
// architecture or one its config contradicts, bad_config for an unreadable or invalid config,
// missing_tensor / wrong_shape when the tensors do not fit the config's graph. `out` is left as it
// was on failure.
[[nodiscard]] weights::Error load_frozen_detector(const std::filesystem::path& path,
                                                  FrozenDetector& out,
                                                  weights::LoadOptions options = {}) noexcept;

}  // namespace mixsup::model
