#pragma once

#include <string>

#include "mixsup/node/node.hpp"

namespace mixsup::node {

// "reason=count ..." for every non-zero drop and refusal reason, or "none".
[[nodiscard]] std::string drops_text(const NodeCounts& c);

}  // namespace mixsup::node
