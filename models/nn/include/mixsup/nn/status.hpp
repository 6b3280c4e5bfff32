#pragma once

#include <cstdint>
#include <string_view>

namespace mixsup::nn {

// Forward kernels run on the runtime's hot path, which never throws and never aborts: caller
// mistakes come back as values and the outputs are left untouched.
enum class Status : std::uint8_t {
  ok,
  misaligned,          // a buffer does not start on a 64-byte boundary
  buffer_too_small,    // a view's buffer holds fewer floats than its shape needs
  scratch_too_small,   // less scratch than the layer's plan asked for
  shape_mismatch,      // an input, output or parameter does not have the shape the layer needs
  invalid_argument,    // a parameter out of its domain (kernel, stride, padding, epsilon ...)
  index_out_of_range,  // a pillar index or BEV coordinate outside the output
};

[[nodiscard]] constexpr std::string_view describe(Status status) noexcept {
  switch (status) {
    case Status::ok:
      return "ok";
    case Status::misaligned:
      return "buffer not 64-byte aligned";
    case Status::buffer_too_small:
      return "buffer smaller than the view's shape";
    case Status::scratch_too_small:
      return "scratch smaller than the plan asked for";
    case Status::shape_mismatch:
      return "tensor or parameter shape does not fit the layer";
    case Status::invalid_argument:
      return "layer parameter out of range";
    case Status::index_out_of_range:
      return "index or coordinate outside the output";
  }
  return "unknown status";
}

}  // namespace mixsup::nn
