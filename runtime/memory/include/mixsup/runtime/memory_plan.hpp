#pragma once
// The layout of the runtime's one arena: named regions (weights, activations, pools) with their
// sizes and alignments, given offsets in the order they are added. A plan is built at start-up
// (it may allocate); the arena then allocates its total once and hands out views of regions.

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "mixsup/runtime/status.hpp"

namespace mixsup::runtime {

// Cache-line alignment: the default for every region, so no two regions share a line and
// vector loads of a region's start never split a line.
inline constexpr std::size_t kCacheLine = 64;

struct Region {
  std::string name;
  std::size_t bytes = 0;
  std::size_t alignment = kCacheLine;
  std::size_t offset = 0;
};

class MemoryPlan {
 public:
  // Appends a region at the next offset that satisfies its alignment (a power of two, at least
  // 1; zero bytes is allowed and gets an offset, so a capacity of 0 needs no special case).
  [[nodiscard]] Status add(std::string_view name, std::size_t bytes,
                           std::size_t alignment = kCacheLine);

  // A region of `count` elements of T, aligned to max(alignof(T), kCacheLine).
  template <typename T>
  [[nodiscard]] Status add_array(std::string_view name, std::size_t count) {
    if (count > static_cast<std::size_t>(-1) / sizeof(T)) {
      return Status::size_overflow;
    }
    return add(name, count * sizeof(T), alignof(T) > kCacheLine ? alignof(T) : kCacheLine);
  }

  [[nodiscard]] const std::vector<Region>& regions() const noexcept { return regions_; }
  [[nodiscard]] const Region* find(std::string_view name) const noexcept;
  // Bytes the arena allocates: the end of the last region rounded up to a cache line.
  [[nodiscard]] std::size_t total_bytes() const noexcept;
  // The largest alignment any region asked for (the arena's base alignment).
  [[nodiscard]] std::size_t max_alignment() const noexcept { return max_alignment_; }

  // One line per region (name, bytes, offset, alignment) and the total: `--print-plan`.
  [[nodiscard]] std::string format() const;
  void print(std::FILE* out) const;

 private:
  std::vector<Region> regions_;
  std::size_t end_ = 0;
  std::size_t max_alignment_ = kCacheLine;
};

}  // namespace mixsup::runtime
