#include "mixsup/runtime/latest_queue.hpp"

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "stress.hpp"

namespace mixsup::runtime {
namespace {

class LatestQueueTest : public ::testing::TestWithParam<std::size_t> {};

TEST(LatestQueueBasicsTest, FullQueueHandsTheOldestBack) {
  std::vector<LatestQueue::Cell> cells(2);
  LatestQueue q;
  ASSERT_EQ(q.bind(cells), Status::ok);
  std::uint32_t back = 99;
  EXPECT_FALSE(q.push(1, back));
  EXPECT_FALSE(q.push(2, back));
  EXPECT_TRUE(q.push(3, back));
  EXPECT_EQ(back, 1U);
  EXPECT_TRUE(q.push(4, back));
  EXPECT_EQ(back, 2U);
  EXPECT_EQ(q.size(), 2U);
  std::uint32_t v = 0;
  ASSERT_TRUE(q.pop(v));
  EXPECT_EQ(v, 3U);
  EXPECT_FALSE(q.push(5, back));  // room again
  ASSERT_TRUE(q.pop(v));
  EXPECT_EQ(v, 4U);
  ASSERT_TRUE(q.pop(v));
  EXPECT_EQ(v, 5U);
  EXPECT_FALSE(q.pop(v));
}

TEST(LatestQueueBasicsTest, RefusesBadCapacityAndUnboundUse) {
  std::vector<LatestQueue::Cell> cells(3);
  LatestQueue q;
  std::uint32_t v = 0;
  EXPECT_FALSE(q.pop(v));
  EXPECT_FALSE(q.push(1, v));
  EXPECT_EQ(q.bind(cells), Status::invalid_argument);
  EXPECT_EQ(q.bind(std::span<LatestQueue::Cell>(cells).first(1)), Status::ok);
}

// Every value pushed ends exactly once: taken by the consumer, handed back to the producer, or
// left in the queue; and both sides see values in the order they were pushed.
TEST_P(LatestQueueTest, TwoThreadStressLosesAndDuplicatesNothing) {
  MIXSUP_REQUIRE_THREADS();
  constexpr std::uint32_t kValues = 300'000;
  std::vector<LatestQueue::Cell> cells(GetParam());
  LatestQueue q;
  ASSERT_EQ(q.bind(cells), Status::ok);
  std::vector<std::uint32_t> reclaimed;
  std::vector<std::uint32_t> taken;
  reclaimed.reserve(kValues);
  taken.reserve(kValues);
  std::atomic<bool> done{false};

  std::thread producer([&] {
    for (std::uint32_t i = 0; i < kValues; ++i) {
      std::uint32_t back = 0;
      if (q.push(i, back)) {
        reclaimed.push_back(back);
      }
      if (i % 64 == 0) {
        std::this_thread::yield();  // let the consumer catch up now and then
      }
    }
    done.store(true, std::memory_order_release);
  });
  std::uint32_t spins = 0;
  for (;;) {
    std::uint32_t v = 0;
    if (q.pop(v)) {
      taken.push_back(v);
      continue;
    }
    if (done.load(std::memory_order_acquire) && q.size() == 0) {
      break;
    }
    testing::backoff(spins);
  }
  producer.join();
  std::uint32_t v = 0;
  while (q.pop(v)) {
    taken.push_back(v);
  }

  std::vector<int> seen(kValues, 0);
  for (std::size_t i = 0; i < taken.size(); ++i) {
    ++seen[taken[i]];
    if (i > 0) {
      ASSERT_LT(taken[i - 1], taken[i]) << "consumer order broken at " << i;
    }
  }
  for (std::size_t i = 0; i < reclaimed.size(); ++i) {
    ++seen[reclaimed[i]];
    if (i > 0) {
      ASSERT_LT(reclaimed[i - 1], reclaimed[i]) << "reclaim order broken at " << i;
    }
  }
  std::size_t wrong = 0;
  for (int s : seen) {
    wrong += s != 1 ? 1U : 0U;
  }
  EXPECT_EQ(wrong, 0U);
  EXPECT_EQ(taken.size() + reclaimed.size(), kValues);
  EXPECT_GT(taken.size(), 0U);
  RecordProperty("reclaimed", static_cast<int>(reclaimed.size()));
}

INSTANTIATE_TEST_SUITE_P(Depths, LatestQueueTest, ::testing::Values(1U, 2U, 8U));

}  // namespace
}  // namespace mixsup::runtime
