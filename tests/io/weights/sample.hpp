#pragma once
// Shared fixtures of the weights tests: seeded sample tensors, a scratch folder, and byte
// patching that re-seals the checksum so a crafted fault reaches the check it targets.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/weights/format.hpp"
#include "mixsup/weights/writer.hpp"

namespace mixsup::weights::testing {

// Own mapping from the engine's bits, identical on every platform.
inline float uniform(std::mt19937& rng, float lo, float hi) {
  return lo + (hi - lo) * static_cast<float>(rng() >> 8U) * (1.0F / 16777216.0F);
}

inline std::vector<float> random_floats(std::size_t n, std::uint32_t seed, float lo = -1.0F,
                                        float hi = 1.0F) {
  std::mt19937 rng(seed);
  std::vector<float> v(n);
  for (float& x : v) {
    x = uniform(rng, lo, hi);
  }
  return v;
}

inline constexpr const char* kArchitecture = "pointpillars_v1";
inline constexpr const char* kConfig =
    R"({"voxel":{"size":[0.16,0.16,4.0],"range":[0,-39.68,-3,69.12,39.68,1],"max_pillars":12000},)"
    R"("post":{"score_threshold":0.1,"nms_iou":0.01,"max_detections":100},"note":"µ ok"})";

// Tensors of several ranks and sizes (one of zero floats, one scalar), so that the padding
// between them is exercised.
struct Sample {
  std::vector<std::string> names{"pfn.linear.weight", "pfn.linear.bias", "backbone.0.weight",
                                 "head.heatmap.bias", "scalar",          "empty"};
  std::vector<std::vector<std::int64_t>> shapes{{9, 64}, {64}, {3, 3, 64, 64}, {3}, {}, {0, 4}};
  std::vector<std::vector<float>> data;

  Sample() {
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      std::size_t n = 1;
      for (const std::int64_t d : shapes[i]) {
        n *= static_cast<std::size_t>(d);
      }
      data.push_back(random_floats(n, 100U + static_cast<std::uint32_t>(i), -3.0F, 3.0F));
    }
  }

  [[nodiscard]] std::vector<TensorSource> sources() const {
    std::vector<TensorSource> out;
    for (std::size_t i = 0; i < names.size(); ++i) {
      out.push_back({names[i], shapes[i], data[i]});
    }
    return out;
  }

  [[nodiscard]] std::vector<std::byte> bytes() const {
    std::vector<std::byte> out;
    const std::vector<TensorSource> s = sources();
    const Error error = serialize_weights(kArchitecture, kConfig, s, out);
    if (!error.ok()) {
      throw std::runtime_error(error.message());
    }
    return out;
  }
};

class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("mixsup_weights_" + tag + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void write_bytes(const std::filesystem::path& path, std::span<const std::byte> bytes) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

inline std::uint64_t get_le(const std::vector<std::byte>& b, std::size_t at, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) {
    v |= static_cast<std::uint64_t>(b.at(at + i)) << (8U * i);
  }
  return v;
}

inline std::uint64_t get_u64(const std::vector<std::byte>& b, std::size_t at) {
  return get_le(b, at, 8);
}

inline std::uint32_t get_u32(const std::vector<std::byte>& b, std::size_t at) {
  return static_cast<std::uint32_t>(get_le(b, at, 4));
}

inline void put_u64(std::vector<std::byte>& b, std::size_t at, std::uint64_t v, int n = 8) {
  for (int i = 0; i < n; ++i) {
    b[at + static_cast<std::size_t>(i)] =
        static_cast<std::byte>((v >> (8U * static_cast<unsigned>(i))) & 0xFFU);
  }
}

inline void put_u32(std::vector<std::byte>& b, std::size_t at, std::uint32_t v) {
  put_u64(b, at, v, 4);
}

// Recomputes the trailing CRC-32 after a patch.
inline void reseal(std::vector<std::byte>& b) {
  const std::size_t checked = b.size() - kTrailerBytes;
  put_u32(b, checked, crc32(std::span<const std::byte>(b.data(), checked)));
}

// Byte offset of table entry `index` in a file (entries walked as README.md lays them out).
inline std::size_t table_entry(const std::vector<std::byte>& b, std::size_t index) {
  std::size_t at = kPreambleBytes + round_up(get_u32(b, preamble::arch_bytes), 8) +
                   round_up(get_u64(b, preamble::config_bytes), 8);
  for (std::size_t i = 0; i < index; ++i) {
    at += kTableEntryFixedBytes + 8 * get_u32(b, at + 8) + round_up(get_u32(b, at), 8);
  }
  return at;
}

}  // namespace mixsup::weights::testing
