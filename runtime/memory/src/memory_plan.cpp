#include "mixsup/runtime/memory_plan.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace mixsup::runtime {
namespace {

constexpr std::size_t kMax = std::numeric_limits<std::size_t>::max();

bool is_power_of_two(std::size_t v) noexcept {
  return v != 0 && (v & (v - 1)) == 0;
}

// Rounds v up to a multiple of the power of two a; false on overflow.
bool align_up(std::size_t v, std::size_t a, std::size_t& out) noexcept {
  if (v > kMax - (a - 1)) {
    return false;
  }
  out = (v + a - 1) & ~(a - 1);
  return true;
}

}  // namespace

Status MemoryPlan::add(std::string_view name, std::size_t bytes, std::size_t alignment) {
  if (name.empty() || !is_power_of_two(alignment)) {
    return Status::invalid_argument;
  }
  if (find(name) != nullptr) {
    return Status::duplicate_region;
  }
  std::size_t offset = 0;
  if (!align_up(end_, alignment, offset) || bytes > kMax - offset) {
    return Status::size_overflow;
  }
  std::size_t total = 0;
  if (!align_up(offset + bytes, kCacheLine, total)) {
    return Status::size_overflow;
  }
  regions_.push_back({std::string(name), bytes, alignment, offset});
  end_ = offset + bytes;
  max_alignment_ = std::max(max_alignment_, alignment);
  return Status::ok;
}

const Region* MemoryPlan::find(std::string_view name) const noexcept {
  for (const Region& r : regions_) {
    if (r.name == name) {
      return &r;
    }
  }
  return nullptr;
}

std::size_t MemoryPlan::total_bytes() const noexcept {
  std::size_t total = 0;
  // add() checked that this cannot overflow.
  align_up(end_, kCacheLine, total);
  return total;
}

std::string MemoryPlan::format() const {
  std::size_t width = 6;
  for (const Region& r : regions_) {
    width = std::max(width, r.name.size());
  }
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-*s %14s %14s %6s\n", static_cast<int>(width), "region",
                "bytes", "offset", "align");
  out += line;
  for (const Region& r : regions_) {
    std::snprintf(line, sizeof line, "%-*s %14zu %14zu %6zu\n", static_cast<int>(width),
                  r.name.c_str(), r.bytes, r.offset, r.alignment);
    out += line;
  }
  const std::size_t total = total_bytes();
  std::snprintf(line, sizeof line, "%-*s %14zu bytes (%.2f MiB) in %zu regions\n",
                static_cast<int>(width), "total", total,
                static_cast<double>(total) / (1024.0 * 1024.0), regions_.size());
  out += line;
  return out;
}

void MemoryPlan::print(std::FILE* out) const {
  const std::string text = format();
  std::fwrite(text.data(), 1, text.size(), out);
}

}  // namespace mixsup::runtime
