#pragma once
// A wake-up call from one thread to one waiting thread that takes no lock and allocates
// nothing, so that an idle consumer sleeps in the kernel instead of polling.
//
//   consumer:  const auto seen = bell.sequence();   // BEFORE looking for work
//              if (!take(work)) { bell.wait(seen, timeout_ns); }
//   producer:  publish(work); bell.ring();
//
// Why it cannot miss a ring: wait() sleeps only while the sequence still equals `seen`, and the
// kernel checks that atomically with going to sleep (a Linux futex). A ring between the
// consumer's look and its sleep has moved the sequence, so wait() returns at once. The producer
// makes the futex system call only when a consumer has announced itself asleep (a Dekker pair of
// sequentially consistent operations on `sleepers_` and `seq_`), so a busy consumer costs the
// producer one atomic increment per ring and no system call.
//
// The timeout bounds every wait, so a stop flag is seen even if nobody rings. Outside Linux the
// wait falls back to short sleeps (bounded, lock-free, but polling).

#include <atomic>
#include <cstdint>

#include "mixsup/runtime/counter.hpp"
#include "mixsup/runtime/memory_plan.hpp"

namespace mixsup::runtime {

class Doorbell {
 public:
  Doorbell() = default;
  Doorbell(const Doorbell&) = delete;
  Doorbell& operator=(const Doorbell&) = delete;

  // Producer, after publishing work (or to wake the consumer for a stop request).
  void ring() noexcept;

  // Consumer: the value to pass to wait(); read it before checking for work.
  [[nodiscard]] std::uint32_t sequence() const noexcept {
    return seq_.load(std::memory_order_acquire);
  }

  // Consumer: blocks until ring() moves the sequence past `seen` or timeout_ns elapses (or a
  // spurious wake-up). Returns at once when it has already moved. True when it has moved.
  bool wait(std::uint32_t seen, std::int64_t timeout_ns) noexcept;

  // Sleeps the consumer entered, and wake-up system calls the producer made.
  [[nodiscard]] std::uint64_t sleeps() const noexcept { return sleeps_.value(); }
  [[nodiscard]] std::uint64_t wakes() const noexcept { return wakes_.value(); }

 private:
  alignas(kCacheLine) std::atomic<std::uint32_t> seq_{0};
  std::atomic<std::uint32_t> sleepers_{0};
  Counter sleeps_;
  Counter wakes_;
};

}  // namespace mixsup::runtime
