#pragma once
// Writes a frozen-weights file (offline: the export step). Tensors are float32; shapes are any
// rank up to kMaxRank, in the layout the forward kernels read (see mixsup/nn/conv.hpp).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/weights/error.hpp"

namespace mixsup::weights {

struct TensorSource {
  std::string name;
  std::vector<std::int64_t> shape;  // empty: a scalar
  std::span<const float> data;      // exactly the product of shape floats
};

// The whole file as bytes; refuses (invalid_argument) an empty architecture name, a config that
// is not JSON, an empty or duplicate tensor name, a negative dimension or a data size that does
// not match its shape. `out` is replaced only on success.
[[nodiscard]] Error serialize_weights(std::string_view architecture, std::string_view config_json,
                                      std::span<const TensorSource> tensors,
                                      std::vector<std::byte>& out);

// serialize_weights, then writes `path` through a temporary file in the same folder and a
// rename, so a reader never sees a half-written file.
[[nodiscard]] Error write_weights(const std::filesystem::path& path, std::string_view architecture,
                                  std::string_view config_json,
                                  std::span<const TensorSource> tensors);

}  // namespace mixsup::weights
