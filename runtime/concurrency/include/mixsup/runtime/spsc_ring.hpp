#pragma once
// A lock-free single-producer / single-consumer ring of trivially copyable items (rigtorp's
// design). The write index and the producer's copy of the read index share one cache line, the
// read index and the consumer's copy of the write index another, so each side touches the
// other's line only when its cached copy says the ring is full (or empty). Indices grow without
// wrapping back (64-bit: centuries at any rate) and are masked into a power-of-two capacity.
//
// Storage comes from the caller (the arena) and is fixed by bind(); nothing allocates.
// try_push from one thread, try_pop from one other thread; capacity()/size() from any.

#include <atomic>
#include <cstddef>
#include <span>
#include <type_traits>

#include "mixsup/runtime/memory_plan.hpp"
#include "mixsup/runtime/status.hpp"

namespace mixsup::runtime {

template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "ring items are copied as bytes");

 public:
  SpscRing() = default;
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Before either side runs: storage.size() must be a power of two (>= 1). Resets the ring.
  [[nodiscard]] Status bind(std::span<T> storage) noexcept {
    const std::size_t n = storage.size();
    if (n == 0 || (n & (n - 1)) != 0) {
      return Status::invalid_argument;
    }
    slots_ = storage.data();
    mask_ = n - 1;
    capacity_ = n;
    write_.store(0, std::memory_order_relaxed);
    read_.store(0, std::memory_order_relaxed);
    read_cache_ = 0;
    write_cache_ = 0;
    return Status::ok;
  }

  // Producer. False when full (an unbound ring is always full).
  [[nodiscard]] bool try_push(const T& item) noexcept {
    const std::size_t w = write_.load(std::memory_order_relaxed);
    if (w - read_cache_ == capacity_) {
      read_cache_ = read_.load(std::memory_order_acquire);
      if (w - read_cache_ == capacity_) {
        return false;
      }
    }
    slots_[w & mask_] = item;
    write_.store(w + 1, std::memory_order_release);
    return true;
  }

  // Consumer. False when empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    const std::size_t r = read_.load(std::memory_order_relaxed);
    if (r == write_cache_) {
      write_cache_ = write_.load(std::memory_order_acquire);
      if (r == write_cache_) {
        return false;
      }
    }
    out = slots_[r & mask_];
    read_.store(r + 1, std::memory_order_release);
    return true;
  }

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  // Items in the ring at some recent moment (exact when both sides are idle).
  [[nodiscard]] std::size_t size() const noexcept {
    const std::size_t r = read_.load(std::memory_order_acquire);
    const std::size_t w = write_.load(std::memory_order_acquire);
    return w >= r ? w - r : 0;
  }

 private:
  // Producer's line.
  alignas(kCacheLine) std::atomic<std::size_t> write_{0};
  std::size_t read_cache_ = 0;
  // Consumer's line.
  alignas(kCacheLine) std::atomic<std::size_t> read_{0};
  std::size_t write_cache_ = 0;
  // Read-only after bind(): shared clean by both caches.
  alignas(kCacheLine) T* slots_ = nullptr;
  std::size_t mask_ = 0;
  std::size_t capacity_ = 0;
};

}  // namespace mixsup::runtime
