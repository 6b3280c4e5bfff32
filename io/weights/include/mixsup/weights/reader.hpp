#pragma once
// Loads and validates a frozen-weights file. The runtime calls this at start-up: every fault
// comes back as an Error naming it, never as an exception, and a loaded file is immutable.
// Tensor data live in the mapping (or the fallback buffer) and are 64-byte aligned.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/weights/error.hpp"
#include "mixsup/weights/format.hpp"

namespace mixsup::weights {

struct TensorInfo {
  std::string name;
  DType dtype = DType::float32;
  std::vector<std::int64_t> shape;
  std::uint64_t offset = 0;  // from the payload's start
  std::uint64_t bytes = 0;
  const float* data = nullptr;

  [[nodiscard]] std::size_t count() const noexcept { return bytes / sizeof(float); }
  [[nodiscard]] std::span<const float> floats() const noexcept { return {data, count()}; }
};

struct TensorSpec {
  std::string name;
  std::vector<std::int64_t> shape;
};

// What the caller's network needs. An empty architecture accepts any; every listed tensor must
// exist with exactly that shape (the file may hold more).
struct Expectation {
  std::string architecture;
  std::vector<TensorSpec> tensors;
};

struct LoadOptions {
  bool use_mmap = true;  // false: read into an aligned buffer (also the fallback when mmap fails)
};

class WeightsFile {
 public:
  WeightsFile() noexcept = default;
  WeightsFile(const WeightsFile&) = delete;
  WeightsFile& operator=(const WeightsFile&) = delete;
  WeightsFile(WeightsFile&& other) noexcept;
  WeightsFile& operator=(WeightsFile&& other) noexcept;
  ~WeightsFile();

  [[nodiscard]] const std::string& architecture() const noexcept { return architecture_; }
  [[nodiscard]] const std::string& config_json() const noexcept { return config_; }
  [[nodiscard]] std::uint32_t version() const noexcept { return version_; }
  [[nodiscard]] const std::vector<TensorInfo>& tensors() const noexcept { return tensors_; }
  [[nodiscard]] bool memory_mapped() const noexcept { return mapped_; }
  // nullptr when the file holds no tensor of that name.
  [[nodiscard]] const TensorInfo* find(std::string_view name) const noexcept;

 private:
  friend Error load_weights(const std::filesystem::path&, const Expectation&, WeightsFile&,
                            LoadOptions) noexcept;
  friend Error parse_weights(std::span<const std::byte>, const Expectation&, WeightsFile&,
                             std::string_view) noexcept;
  void release() noexcept;

  std::byte* bytes_ = nullptr;  // the whole file
  std::size_t size_ = 0;
  bool mapped_ = false;  // munmap, else aligned operator delete
  std::uint32_t version_ = 0;
  std::string architecture_;
  std::string config_;
  std::vector<TensorInfo> tensors_;
};

// Loads `path`, checks it completely (layout, checksum, table, config) and then against
// `expected`. On failure `out` is left as it was.
[[nodiscard]] Error load_weights(const std::filesystem::path& path, const Expectation& expected,
                                 WeightsFile& out, LoadOptions options = {}) noexcept;

// The same checks on bytes already in memory (copied into an aligned buffer); `source` names
// them in messages.
[[nodiscard]] Error parse_weights(std::span<const std::byte> bytes, const Expectation& expected,
                                  WeightsFile& out, std::string_view source = "<memory>") noexcept;

}  // namespace mixsup::weights
