#include "mixsup/runtime/arena.hpp"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>

#include <gtest/gtest.h>

#include "mixsup/runtime/memory_plan.hpp"

namespace mixsup::runtime {
namespace {

bool aligned_to(const void* p, std::size_t a) {
  return reinterpret_cast<std::uintptr_t>(p) % a == 0;
}

MemoryPlan three_regions() {
  MemoryPlan plan;
  EXPECT_EQ(plan.add("a", 10), Status::ok);
  EXPECT_EQ(plan.add("b", 100, 256), Status::ok);
  EXPECT_EQ(plan.add("c", 1, 1), Status::ok);
  return plan;
}

TEST(MemoryPlanTest, OffsetsFollowAlignmentInOrder) {
  const MemoryPlan plan = three_regions();
  ASSERT_EQ(plan.regions().size(), 3U);
  EXPECT_EQ(plan.find("a")->offset, 0U);
  EXPECT_EQ(plan.find("b")->offset, 256U);  // next multiple of 256 after 10
  EXPECT_EQ(plan.find("c")->offset, 356U);  // alignment 1: right after b
  EXPECT_EQ(plan.total_bytes(), 384U);      // 357 rounded up to a cache line
  EXPECT_EQ(plan.max_alignment(), 256U);
  EXPECT_EQ(plan.find("d"), nullptr);
}

TEST(MemoryPlanTest, RefusesBadRegions) {
  MemoryPlan plan;
  EXPECT_EQ(plan.add("x", 8), Status::ok);
  EXPECT_EQ(plan.add("x", 8), Status::duplicate_region);
  EXPECT_EQ(plan.add("", 8), Status::invalid_argument);
  EXPECT_EQ(plan.add("y", 8, 0), Status::invalid_argument);
  EXPECT_EQ(plan.add("y", 8, 48), Status::invalid_argument);
  EXPECT_EQ(plan.add("y", std::numeric_limits<std::size_t>::max() - 8), Status::size_overflow);
  EXPECT_EQ(plan.add_array<double>("z", std::numeric_limits<std::size_t>::max() / 4),
            Status::size_overflow);
  EXPECT_EQ(plan.regions().size(), 1U);  // failed adds leave the plan as it was
  EXPECT_EQ(plan.total_bytes(), 64U);
  EXPECT_EQ(plan.add("empty", 0), Status::ok);  // a zero capacity is a region too
  EXPECT_EQ(plan.find("empty")->offset, 64U);
}

TEST(MemoryPlanTest, FormatListsEveryRegionAndTheTotal) {
  const MemoryPlan plan = three_regions();
  const std::string text = plan.format();
  for (const char* needle : {"region", "a ", "b ", "c ", "256", "356", "total", "384"}) {
    EXPECT_NE(text.find(needle), std::string::npos) << needle << " missing in\n" << text;
  }
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5);  // header, 3 regions, total
}

TEST(ArenaTest, RegionsAreAlignedDisjointAndZeroed) {
  Arena arena;
  ASSERT_EQ(arena.allocate(three_regions()), Status::ok);
  EXPECT_TRUE(aligned_to(arena.data(), 256));
  EXPECT_EQ(arena.size(), 512U);  // 384 rounded up to the 256-byte base alignment
  std::span<std::byte> a;
  std::span<std::byte> b;
  std::span<std::byte> c;
  ASSERT_EQ(arena.bytes("a", a), Status::ok);
  ASSERT_EQ(arena.bytes("b", b), Status::ok);
  ASSERT_EQ(arena.bytes("c", c), Status::ok);
  EXPECT_EQ(a.size(), 10U);
  EXPECT_EQ(b.size(), 100U);
  EXPECT_EQ(c.size(), 1U);
  EXPECT_TRUE(aligned_to(b.data(), 256));
  EXPECT_EQ(b.data() - arena.data(), 256);
  for (std::byte x : b) {
    ASSERT_EQ(x, std::byte{0});
  }
  std::memset(a.data(), 0xAA, a.size());
  std::memset(c.data(), 0xCC, c.size());
  for (std::byte x : b) {
    ASSERT_EQ(x, std::byte{0});
  }
}

TEST(ArenaTest, TypedViewsCheckBoundsAndAlignment) {
  MemoryPlan plan;
  ASSERT_EQ(plan.add_array<float>("floats", 100), Status::ok);
  ASSERT_EQ(plan.add("bytes", 17, 1), Status::ok);
  Arena arena;
  ASSERT_EQ(arena.allocate(plan), Status::ok);

  std::span<float> all;
  ASSERT_EQ(arena.view("floats", all), Status::ok);
  EXPECT_EQ(all.size(), 100U);
  EXPECT_TRUE(aligned_to(all.data(), 64));
  std::span<float> part;
  ASSERT_EQ(arena.view("floats", part, 90, 10), Status::ok);
  EXPECT_EQ(part.data(), all.data() + 90);
  EXPECT_EQ(arena.view("floats", part, 90, 11), Status::out_of_bounds);
  EXPECT_EQ(arena.view("floats", part, 101), Status::out_of_bounds);
  ASSERT_EQ(arena.view("floats", part, 100), Status::ok);  // an empty tail is in bounds
  EXPECT_TRUE(part.empty());
  std::span<double> d;
  ASSERT_EQ(arena.view("floats", d), Status::ok);  // 400 bytes hold 50 doubles
  EXPECT_EQ(d.size(), 50U);
  EXPECT_EQ(arena.view("bytes", d), Status::misaligned);  // alignment 1 < alignof(double)
  EXPECT_EQ(arena.view("nope", d), Status::unknown_region);
  EXPECT_EQ(part.size(), 0U);

  all[99] = 3.5F;
  std::span<float> again;
  ASSERT_EQ(arena.view("floats", again, 99, 1), Status::ok);
  EXPECT_EQ(again[0], 3.5F);
}

TEST(ArenaTest, AllocatesOnceAndRefusesUseBeforeAllocation) {
  Arena arena;
  std::span<std::byte> raw;
  EXPECT_EQ(arena.bytes("a", raw), Status::not_allocated);
  ASSERT_EQ(arena.allocate(three_regions()), Status::ok);
  std::byte* first = arena.data();
  EXPECT_EQ(arena.allocate(three_regions()), Status::already_allocated);
  EXPECT_EQ(arena.data(), first);

  Arena moved(std::move(arena));
  EXPECT_EQ(moved.data(), first);
  EXPECT_FALSE(arena.allocated());  // NOLINT(bugprone-use-after-move): the moved-from state
  ASSERT_EQ(moved.bytes("b", raw), Status::ok);
}

TEST(ArenaTest, ConstructsAtomicsInPlace) {
  MemoryPlan plan;
  ASSERT_EQ(plan.add_array<std::atomic<std::uint64_t>>("counters", 8), Status::ok);
  Arena arena;
  ASSERT_EQ(arena.allocate(plan), Status::ok);
  std::span<std::atomic<std::uint64_t>> counters;
  ASSERT_EQ(arena.construct("counters", counters), Status::ok);
  ASSERT_EQ(counters.size(), 8U);
  counters[7].fetch_add(5);
  EXPECT_EQ(counters[7].load(), 5U);
  EXPECT_EQ(counters[0].load(), 0U);
}

TEST(ArenaTest, LockFailureIsReportedNotFatal) {
  MemoryPlan plan;
  // Bigger than the usual 8 MiB RLIMIT_MEMLOCK, so both outcomes are plausible.
  ASSERT_EQ(plan.add("big", 16U << 20), Status::ok);
  Arena arena;
  ASSERT_EQ(arena.allocate(plan, {.lock_memory = true}), Status::ok);
  if (arena.locked()) {
    EXPECT_EQ(arena.lock_error(), 0);
  } else {
    EXPECT_NE(arena.lock_error(), 0);
  }
  std::span<std::byte> big;
  ASSERT_EQ(arena.bytes("big", big), Status::ok);
  big[big.size() - 1] = std::byte{7};
  EXPECT_EQ(big[big.size() - 1], std::byte{7});

  Arena unlocked;
  ASSERT_EQ(unlocked.allocate(plan), Status::ok);
  EXPECT_FALSE(unlocked.locked());
  EXPECT_EQ(unlocked.lock_error(), 0);
}

}  // namespace
}  // namespace mixsup::runtime
