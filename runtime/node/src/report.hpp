#pragma once

#include <cstdint>
#include <string>

#include "mixsup/node/node.hpp"

namespace mixsup::node {

// "reason=count ..." for every non-zero drop and refusal reason, or "none".
[[nodiscard]] std::string drops_text(const NodeCounts& c);

// Valid clouds that gave no DetectedObjects: queue drops, no slot, network or publish failures.
// taken = published + dropped + refused once the pipeline is idle.
[[nodiscard]] std::uint64_t frames_dropped(const NodeCounts& c) noexcept;

}  // namespace mixsup::node
