#include "mixsup/runtime/doorbell.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

#include <gtest/gtest.h>

#include "mixsup/testing/threads.hpp"

namespace mixsup::runtime {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t elapsed_ns(Clock::time_point since) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - since).count();
}

TEST(DoorbellTest, ARingBeforeTheWaitReturnsAtOnceWithoutSleeping) {
  Doorbell bell;
  const std::uint32_t seen = bell.sequence();
  bell.ring();
  EXPECT_NE(bell.sequence(), seen);
  EXPECT_TRUE(bell.wait(seen, 5'000'000'000));
  EXPECT_EQ(bell.sleeps(), 0U);
  EXPECT_EQ(bell.wakes(), 0U);  // nobody was asleep: no system call
}

TEST(DoorbellTest, AnUnrungWaitTimesOutAndAZeroTimeoutDoesNotSleep) {
  Doorbell bell;
  const std::uint32_t seen = bell.sequence();
  EXPECT_FALSE(bell.wait(seen, 0));
  EXPECT_EQ(bell.sleeps(), 0U);
  const Clock::time_point t0 = Clock::now();
  EXPECT_FALSE(bell.wait(seen, 20'000'000));
  EXPECT_GE(elapsed_ns(t0), 15'000'000);  // it slept (a little less: clock granularity)
  EXPECT_EQ(bell.sleeps(), 1U);
}

TEST(DoorbellTest, ASleepingWaiterIsWokenByTheRing) {
  MIXSUP_REQUIRE_THREADS();
  Doorbell bell;
  const std::uint32_t seen = bell.sequence();
  std::atomic<bool> woke{false};
  std::thread waiter([&] { woke = bell.wait(seen, 30'000'000'000); });
  // Ring only once the waiter is asleep, so the futex wake path is the one tested.
  while (bell.sleeps() == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const Clock::time_point t0 = Clock::now();
  bell.ring();
  waiter.join();
  EXPECT_TRUE(woke.load());
  EXPECT_LT(elapsed_ns(t0), 5'000'000'000);  // far below the 30 s timeout
  EXPECT_EQ(bell.wakes(), 1U);
}

// The consumer pattern under a producer that never pauses and one that always pauses: every
// item arrives, and no wait ever runs into its (long) timeout, which a lost ring would cause.
// (CI once saw a false return 81 ms into the run: a stale wake-up, not a timeout.)
TEST(DoorbellTest, NoRingIsLostBetweenTheLookAndTheSleep) {
  MIXSUP_REQUIRE_THREADS();
  for (const bool pause : {false, true}) {
    Doorbell bell;
    std::atomic<std::uint64_t> published{0};
    constexpr std::uint64_t kItems = 2000;
    std::uint64_t timeouts = 0;
    std::thread consumer([&] {
      std::uint64_t consumed = 0;
      while (consumed < kItems) {
        const std::uint32_t seen = bell.sequence();
        if (published.load(std::memory_order_acquire) > consumed) {
          ++consumed;
          continue;
        }
        // A false return alone is not a lost ring: a wake-up system call of an earlier ring
        // may land on this later sleep (a spurious wake-up). A lost ring sleeps the full 2 s.
        const Clock::time_point t0 = Clock::now();
        if (!bell.wait(seen, 2'000'000'000) && elapsed_ns(t0) >= 1'000'000'000) {
          ++timeouts;
        }
      }
    });
    for (std::uint64_t i = 0; i < kItems; ++i) {
      published.store(i + 1, std::memory_order_release);
      bell.ring();
      if (pause && i % 4 == 0) {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    }
    consumer.join();
    EXPECT_EQ(timeouts, 0U) << (pause ? "pausing producer" : "busy producer");
    if (pause) {
      EXPECT_GT(bell.sleeps(), 0U);  // the consumer did go to sleep
      EXPECT_GT(bell.wakes(), 0U);
    }
  }
}

}  // namespace
}  // namespace mixsup::runtime
