#include "mixsup/runtime/arena.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sys/mman.h>
#include <utility>

namespace mixsup::runtime {

Arena::~Arena() {
  release();
}

Arena::Arena(Arena&& other) noexcept
    : plan_(std::move(other.plan_)),
      base_(std::exchange(other.base_, nullptr)),
      size_(std::exchange(other.size_, 0)),
      locked_(std::exchange(other.locked_, false)),
      lock_error_(std::exchange(other.lock_error_, 0)) {}

Arena& Arena::operator=(Arena&& other) noexcept {
  if (this != &other) {
    release();
    plan_ = std::move(other.plan_);
    base_ = std::exchange(other.base_, nullptr);
    size_ = std::exchange(other.size_, 0);
    locked_ = std::exchange(other.locked_, false);
    lock_error_ = std::exchange(other.lock_error_, 0);
  }
  return *this;
}

void Arena::release() noexcept {
  if (base_ != nullptr) {
    if (locked_) {
      munlock(base_, size_);
    }
    std::free(base_);
    base_ = nullptr;
  }
  size_ = 0;
  locked_ = false;
}

Status Arena::allocate(const MemoryPlan& plan, const ArenaOptions& options) {
  if (base_ != nullptr) {
    return Status::already_allocated;
  }
  // Never a zero-byte allocation: an empty plan still gets one line, so data() is never null
  // for an allocated arena.
  const std::size_t total = plan.total_bytes() == 0 ? kCacheLine : plan.total_bytes();
  // total is a multiple of kCacheLine, and of every region's alignment up to that; larger
  // alignments need the base aligned to them as well.
  const std::size_t alignment = plan.max_alignment();
  if (total % alignment != 0) {
    // Rounding further is safe: the plan's offsets stay valid.
    const std::size_t rounded = (total + alignment - 1) / alignment * alignment;
    if (rounded < total) {
      return Status::size_overflow;
    }
    base_ = static_cast<std::byte*>(std::aligned_alloc(alignment, rounded));
    size_ = rounded;
  } else {
    base_ = static_cast<std::byte*>(std::aligned_alloc(alignment, total));
    size_ = total;
  }
  if (base_ == nullptr) {
    size_ = 0;
    return Status::out_of_memory;
  }
  // Writing every byte faults every page in now rather than on the hot path.
  std::memset(base_, 0, size_);
  plan_ = plan;
  if (options.lock_memory) {
    if (mlock(base_, size_) == 0) {
      locked_ = true;
      lock_error_ = 0;
    } else {
      lock_error_ = errno;
    }
  }
  return Status::ok;
}

Status Arena::bytes(std::string_view name, std::span<std::byte>& out) const noexcept {
  return typed_bytes(name, 1, 1, 0, whole, out);
}

Status Arena::typed_bytes(std::string_view name, std::size_t alignment, std::size_t element_size,
                          std::size_t first, std::size_t count,
                          std::span<std::byte>& out) const noexcept {
  if (base_ == nullptr) {
    return Status::not_allocated;
  }
  const Region* region = plan_.find(name);
  if (region == nullptr) {
    return Status::unknown_region;
  }
  if (region->alignment < alignment) {
    return Status::misaligned;
  }
  const std::size_t capacity = region->bytes / element_size;
  if (first > capacity) {
    return Status::out_of_bounds;
  }
  if (count == whole) {
    count = capacity - first;
  } else if (count > capacity - first) {
    return Status::out_of_bounds;
  }
  out = std::span<std::byte>(base_ + region->offset + first * element_size, count * element_size);
  return Status::ok;
}

}  // namespace mixsup::runtime
