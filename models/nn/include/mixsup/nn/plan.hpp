#pragma once

#include <cstddef>

#include "mixsup/nn/status.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn {

// What one layer needs from its caller for a given input shape: the output's shape and the
// scratch floats its forward uses (0 for most layers). A caller sums these over a network and
// its capacity (max pillars, canvas size, batch) to lay out all memory once; a forward given
// that much scratch never fails for lack of it.
struct LayerPlan {
  Status status = Status::ok;
  Shape output{};
  std::size_t scratch_floats = 0;
};

}  // namespace mixsup::nn
