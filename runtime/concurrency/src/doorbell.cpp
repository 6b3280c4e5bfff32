#include "mixsup/runtime/doorbell.hpp"

#if defined(__linux__)
#include <ctime>
#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>
#else
#include <chrono>
#include <thread>
#endif

namespace mixsup::runtime {

namespace {

#if defined(__linux__)
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
                  std::atomic<std::uint32_t>::is_always_lock_free,
              "the futex word is the atomic's own storage");

// The futex word is the atomic's storage (what libstdc++'s own atomic wait does).
std::uint32_t* word(std::atomic<std::uint32_t>& a) noexcept {
  return reinterpret_cast<std::uint32_t*>(&a);
}
#endif

}  // namespace

void Doorbell::ring() noexcept {
  seq_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) == 0) {
    return;
  }
  wakes_.add();
#if defined(__linux__)
  syscall(SYS_futex, word(seq_), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
#endif
}

bool Doorbell::wait(std::uint32_t seen, std::int64_t timeout_ns) noexcept {
  if (seq_.load(std::memory_order_seq_cst) != seen) {
    return true;
  }
  if (timeout_ns <= 0) {
    return false;
  }
  sleepers_.fetch_add(1, std::memory_order_seq_cst);
  if (seq_.load(std::memory_order_seq_cst) == seen) {
    sleeps_.add();
#if defined(__linux__)
    // A relative timeout; EINTR, EAGAIN (the word moved) and ETIMEDOUT all just return.
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(timeout_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(timeout_ns % 1'000'000'000);
    syscall(SYS_futex, word(seq_), FUTEX_WAIT_PRIVATE, seen, &ts, nullptr, 0);
#else
    constexpr std::int64_t kStepNs = 1'000'000;
    std::this_thread::sleep_for(
        std::chrono::nanoseconds(timeout_ns < kStepNs ? timeout_ns : kStepNs));
#endif
  }
  sleepers_.fetch_sub(1, std::memory_order_seq_cst);
  return seq_.load(std::memory_order_acquire) != seen;
}

}  // namespace mixsup::runtime
