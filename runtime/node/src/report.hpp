#pragma once

#include <cstdint>
#include <string>

#include "mixsup/dds/diagnostics.hpp"
#include "mixsup/node/node.hpp"

namespace mixsup::node {

// "reason=count ..." for every non-zero drop and refusal reason, or "none".
[[nodiscard]] std::string drops_text(const NodeCounts& c);

// Valid clouds that gave no DetectedObjects: queue drops, no slot, network or publish failures.
// taken = published + dropped + refused once the pipeline is idle.
[[nodiscard]] std::uint64_t frames_dropped(const NodeCounts& c) noexcept;

// The node's health over one status period, for /diagnostics: ERROR when a network or publish
// failure happened in it, WARN when a cloud was refused or dropped in it or none arrived,
// else OK; the counters (totals) and rates (of the period) as key-values.
[[nodiscard]] dds::Diagnostic diagnostic(const NodeCounts& now, const NodeCounts& before,
                                         double seconds, const std::string& weights);

}  // namespace mixsup::node
