#pragma once
// Shape checks shared by the backward kernels: every mismatch throws TrainError naming the
// layer and the shapes involved.

#include <cstddef>
#include <sstream>
#include <string>
#include <string_view>

#include "mixsup/nn/tensor.hpp"
#include "mixsup/train/error.hpp"

namespace mixsup::train::detail {

inline std::string to_string(const nn::Shape& s) {
  std::ostringstream out;
  out << '{' << s.n << ", " << s.h << ", " << s.w << ", " << s.c << '}';
  return out.str();
}

inline void require_shape(std::string_view layer, std::string_view what, const nn::Shape& got,
                          const nn::Shape& want) {
  if (got != want) {
    throw TrainError(std::string(layer) + ": " + std::string(what) + " has shape " +
                     to_string(got) + ", expected " + to_string(want));
  }
}

inline void require_size(std::string_view layer, std::string_view what, std::size_t got,
                         std::size_t want) {
  if (got != want) {
    throw TrainError(std::string(layer) + ": " + std::string(what) + " has " + std::to_string(got) +
                     " floats, expected " + std::to_string(want));
  }
}

// An empty span skips a parameter gradient; a non-empty one must have the parameter's size.
inline bool wanted(std::string_view layer, std::string_view what, std::size_t got,
                   std::size_t want) {
  if (got == 0) {
    return false;
  }
  require_size(layer, what, got, want);
  return true;
}

inline bool is_empty_view(const nn::Tensor& t) noexcept {
  return t.data() == nullptr;
}

}  // namespace mixsup::train::detail
