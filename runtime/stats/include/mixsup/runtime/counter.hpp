#pragma once

#include <atomic>
#include <cstdint>

namespace mixsup::runtime {

// A statistic one thread bumps and any thread reads. Relaxed: a reader wants a recent value,
// not an ordering with other memory, and relaxed increments cost no fence.
class Counter {
 public:
  void add(std::uint64_t n = 1) noexcept { value_.fetch_add(n, std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t value() const noexcept {
    return value_.load(std::memory_order_relaxed);
  }

 private:
  std::atomic<std::uint64_t> value_{0};
};
static_assert(std::atomic<std::uint64_t>::is_always_lock_free);

}  // namespace mixsup::runtime
