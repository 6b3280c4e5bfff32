#pragma once

#include <cstdint>
#include <string_view>

namespace mixsup::geometry {

// Geometry functions report caller mistakes as values: they run on the runtime's hot path,
// which never throws and never aborts.
enum class Status : std::uint8_t {
  ok,
  output_too_small,
  scratch_too_small,
  size_mismatch,  // two input spans that must have the same length do not
};

[[nodiscard]] constexpr std::string_view describe(Status status) noexcept {
  switch (status) {
    case Status::ok:
      return "ok";
    case Status::output_too_small:
      return "output span too small";
    case Status::scratch_too_small:
      return "scratch span too small";
    case Status::size_mismatch:
      return "input spans differ in length";
  }
  return "unknown status";
}

}  // namespace mixsup::geometry
