#pragma once
// The hand-off queue of latest-wins: a bounded single-producer / single-consumer queue of slot
// indices whose producer, finding it full, takes the OLDEST entry back instead of failing.
//
// Why this design: with a plain SPSC ring only the consumer may advance the read index, so a
// producer facing a full ring (worker busy) could only drop the NEWEST frame, or wait. Here
// both sides advance the read index `head_` with compare-exchange: the consumer to take an
// entry, the producer to reclaim one. Exactly one compare-exchange from head h to h + 1 can
// succeed, so every entry goes to exactly one side. Entries are std::atomic<uint32_t>: the
// consumer reads entry h before its compare-exchange, and a producer that has just reclaimed h
// may already be overwriting that cell with entry h + capacity; the consumer then loses the
// compare-exchange and discards what it read, and the atomic cell keeps that read race-free.
// The write index `tail_` has one writer (the producer), published with release.
//
// A depth-1 queue is the classic "mailbox" (one waiting frame, replaced by each newer one) and
// is special-cased: one atomic cell that both sides exchange (the producer its new index in,
// the consumer "empty" in), so each side is wait-free and a consumer can never lose a race.
// Deeper queues keep a short FIFO of recent frames that the worker may process in order or
// skip to the newest (SlotPool's newest_only). Both sides are lock-free; the producer never
// loops, the consumer retries only when the producer reclaimed the entry it was reading, and
// gives up (returns false) after a bounded number of such losses. A producer that submits
// back-to-back faster than a cache-line round trip can make a deep queue's consumer lose every
// race for as long as the burst lasts (measured: it does, in a tight loop); at sensor rates
// (a frame every 50-100 ms) that cannot happen, and the default frame pool is a mailbox.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/runtime/memory_plan.hpp"
#include "mixsup/runtime/status.hpp"

namespace mixsup::runtime {

class LatestQueue {
 public:
  using Cell = std::atomic<std::uint32_t>;

  LatestQueue() = default;
  LatestQueue(const LatestQueue&) = delete;
  LatestQueue& operator=(const LatestQueue&) = delete;

  // Before either side runs: a power-of-two number of cells (>= 1).
  [[nodiscard]] Status bind(std::span<Cell> cells) noexcept;

  // Producer. Always enqueues `value` (anything but 0xFFFFFFFF). Returns true when the queue was
  // full and its oldest entry was taken back into `reclaimed` (that entry is the producer's again).
  [[nodiscard]] bool push(std::uint32_t value, std::uint32_t& reclaimed) noexcept;

  // Consumer. False when empty (or, rarely, when the producer kept reclaiming under it).
  [[nodiscard]] bool pop(std::uint32_t& out) noexcept;

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }
  [[nodiscard]] std::size_t size() const noexcept;

 private:
  static constexpr int kMaxPopAttempts = 8;
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFU;  // never a value (slot indices are small)

  // Consumer's line (the producer writes it only when reclaiming).
  alignas(kCacheLine) std::atomic<std::uint64_t> head_{0};
  std::uint64_t tail_cache_ = 0;
  // Producer's line.
  alignas(kCacheLine) std::atomic<std::uint64_t> tail_{0};
  std::uint64_t head_cache_ = 0;
  // The depth-1 mailbox, on a line of its own.
  alignas(kCacheLine) Cell mailbox_{kEmpty};
  // Read-only after bind().
  alignas(kCacheLine) Cell* cells_ = nullptr;
  std::uint64_t mask_ = 0;
  std::uint64_t capacity_ = 0;
};

}  // namespace mixsup::runtime
