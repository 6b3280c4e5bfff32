#include "mixsup/runtime/spsc_ring.hpp"

#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "stress.hpp"

namespace mixsup::runtime {
namespace {

TEST(SpscRingTest, RefusesCapacitiesThatAreNotPowersOfTwo) {
  std::vector<int> storage(12);
  SpscRing<int> ring;
  EXPECT_EQ(ring.bind(std::span<int>(storage).first(0)), Status::invalid_argument);
  EXPECT_EQ(ring.bind(std::span<int>(storage).first(12)), Status::invalid_argument);
  int x = 0;
  EXPECT_FALSE(ring.try_push(1));  // unbound: always full and empty
  EXPECT_FALSE(ring.try_pop(x));
  EXPECT_EQ(ring.bind(std::span<int>(storage).first(8)), Status::ok);
  EXPECT_EQ(ring.capacity(), 8U);
}

TEST(SpscRingTest, FifoFullAndEmptyAcrossWrapArounds) {
  std::vector<std::uint32_t> storage(4);
  SpscRing<std::uint32_t> ring;
  ASSERT_EQ(ring.bind(storage), Status::ok);
  std::uint32_t next_in = 0;
  std::uint32_t next_out = 0;
  for (int round = 0; round < 10; ++round) {
    while (ring.try_push(next_in)) {
      ++next_in;
    }
    EXPECT_EQ(ring.size(), 4U);
    std::uint32_t v = 0;
    // Take a varying number out so head and tail meet at every cell.
    for (int k = 0; k <= round % 4; ++k) {
      ASSERT_TRUE(ring.try_pop(v));
      EXPECT_EQ(v, next_out++);
    }
  }
  std::uint32_t v = 0;
  while (ring.try_pop(v)) {
    EXPECT_EQ(v, next_out++);
  }
  EXPECT_EQ(next_out, next_in);
  EXPECT_EQ(ring.size(), 0U);
}

TEST(SpscRingTest, CapacityOneWorks) {
  std::uint64_t cell = 0;
  SpscRing<std::uint64_t> ring;
  ASSERT_EQ(ring.bind(std::span<std::uint64_t>(&cell, 1)), Status::ok);
  EXPECT_TRUE(ring.try_push(41));
  EXPECT_FALSE(ring.try_push(42));
  std::uint64_t v = 0;
  EXPECT_TRUE(ring.try_pop(v));
  EXPECT_EQ(v, 41U);
  EXPECT_FALSE(ring.try_pop(v));
}

// An item wider than a register, so a torn copy would show as a mismatch.
struct Item {
  std::uint64_t seq;
  std::uint64_t check;
  std::uint32_t pad[4];
};

TEST(SpscRingTest, TwoThreadStressKeepsEveryItemInOrder) {
  MIXSUP_REQUIRE_THREADS();
  constexpr std::uint64_t kItems = 1'000'000;
  std::vector<Item> storage(64);  // small: the ring is full and empty often
  SpscRing<Item> ring;
  ASSERT_EQ(ring.bind(storage), Status::ok);

  std::thread producer([&] {
    std::uint32_t spins = 0;
    for (std::uint64_t i = 0; i < kItems; ++i) {
      const Item item{i, i * 0x9E3779B97F4A7C15ULL, {static_cast<std::uint32_t>(i), 1, 2, 3}};
      while (!ring.try_push(item)) {
        testing::backoff(spins);
      }
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t bad = 0;
  std::uint32_t spins = 0;
  while (expected < kItems) {
    Item item{};
    if (!ring.try_pop(item)) {
      testing::backoff(spins);
      continue;
    }
    if (item.seq != expected || item.check != expected * 0x9E3779B97F4A7C15ULL ||
        item.pad[0] != static_cast<std::uint32_t>(expected)) {
      ++bad;
    }
    ++expected;
  }
  producer.join();
  EXPECT_EQ(bad, 0U);
  Item rest{};
  EXPECT_FALSE(ring.try_pop(rest));
}

}  // namespace
}  // namespace mixsup::runtime
