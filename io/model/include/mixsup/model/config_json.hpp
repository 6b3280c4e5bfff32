#pragma once
// The detector config as JSON: what the frozen-weights file and checkpoints carry so that a
// reader rebuilds exactly the trained network. Every field is written; reading fills missing
// fields with the defaults (so older files keep loading) and refuses unknown fields, wrong
// types and configs that detectors::validate rejects.

#include <cstdint>
#include <string>
#include <string_view>

#include "mixsup/detectors/config.hpp"

namespace mixsup::model {

[[nodiscard]] std::string config_to_json(const detectors::Config& config);

// What a config without decode.size_prior means. A frozen-weights file written before the prior
// existed was trained on plain log sizes (unit prior); a config a person writes wants the default.
enum class MissingSizePrior : std::uint8_t { default_prior, unit_prior };

// Empty on success (out filled), otherwise the problem ("decode.nms: expected \"circle\" or
// \"rotated\""); out is left as it was on failure. Never throws.
[[nodiscard]] std::string config_from_json(
    std::string_view json, detectors::Config& out,
    MissingSizePrior missing_prior = MissingSizePrior::default_prior) noexcept;

}  // namespace mixsup::model
