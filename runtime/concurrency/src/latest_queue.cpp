#include "mixsup/runtime/latest_queue.hpp"

namespace mixsup::runtime {

Status LatestQueue::bind(std::span<Cell> cells) noexcept {
  const std::size_t n = cells.size();
  if (n == 0 || (n & (n - 1)) != 0) {
    return Status::invalid_argument;
  }
  cells_ = cells.data();
  mask_ = n - 1;
  capacity_ = n;
  head_.store(0, std::memory_order_relaxed);
  tail_.store(0, std::memory_order_relaxed);
  head_cache_ = 0;
  tail_cache_ = 0;
  mailbox_.store(kEmpty, std::memory_order_relaxed);
  return Status::ok;
}

bool LatestQueue::push(std::uint32_t value, std::uint32_t& reclaimed) noexcept {
  if (cells_ == nullptr) {
    return false;  // unbound: SlotPool never gets here (its bind() failed and it refuses work)
  }
  if (capacity_ == 1) {
    // Release publishes the slot's contents; acquire takes back a slot the consumer never saw.
    const std::uint32_t old = mailbox_.exchange(value, std::memory_order_acq_rel);
    if (old == kEmpty) {
      return false;
    }
    reclaimed = old;
    return true;
  }
  const std::uint64_t t = tail_.load(std::memory_order_relaxed);
  bool took_back = false;
  if (t - head_cache_ >= capacity_) {
    head_cache_ = head_.load(std::memory_order_acquire);
    if (t - head_cache_ == capacity_) {
      // Full. Entry h = t - capacity was written by this thread and its cell is not rewritten
      // before this push, so the relaxed read sees it.
      std::uint64_t h = head_cache_;
      const std::uint32_t oldest = cells_[h & mask_].load(std::memory_order_relaxed);
      // Failure means the consumer took h meanwhile: then there is room and nothing to take.
      // Acquire on failure orders the consumer's read of cell h before our overwrite of it.
      if (head_.compare_exchange_strong(h, h + 1, std::memory_order_acq_rel,
                                        std::memory_order_acquire)) {
        reclaimed = oldest;
        took_back = true;
        head_cache_ = h + 1;
      } else {
        head_cache_ = h;
      }
    }
  }
  cells_[t & mask_].store(value, std::memory_order_relaxed);
  tail_.store(t + 1, std::memory_order_release);
  return took_back;
}

bool LatestQueue::pop(std::uint32_t& out) noexcept {
  if (cells_ == nullptr) {
    return false;
  }
  if (capacity_ == 1) {
    const std::uint32_t value = mailbox_.exchange(kEmpty, std::memory_order_acq_rel);
    if (value == kEmpty) {
      return false;
    }
    out = value;
    return true;
  }
  for (int attempt = 0; attempt < kMaxPopAttempts; ++attempt) {
    std::uint64_t h = head_.load(std::memory_order_acquire);
    // ">=", not "==": a reclaim by the producer can move head past our cached tail, and entry
    // h may then not be published yet. Only a tail seen (acquire) above h proves it is.
    if (h >= tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (h >= tail_cache_) {
        return false;
      }
    }
    const std::uint32_t value = cells_[h & mask_].load(std::memory_order_relaxed);
    if (head_.compare_exchange_strong(h, h + 1, std::memory_order_acq_rel,
                                      std::memory_order_relaxed)) {
      out = value;
      return true;
    }
    // The producer reclaimed entry h; the next one is there (the queue was full).
  }
  return false;
}

std::size_t LatestQueue::size() const noexcept {
  if (capacity_ == 1) {
    return mailbox_.load(std::memory_order_acquire) == kEmpty ? 0 : 1;
  }
  const std::uint64_t h = head_.load(std::memory_order_acquire);
  const std::uint64_t t = tail_.load(std::memory_order_acquire);
  return t >= h ? static_cast<std::size_t>(t - h) : 0;
}

}  // namespace mixsup::runtime
