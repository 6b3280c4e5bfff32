#include "mixsup/runtime/slot_pool.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/geometry/point.hpp"
#include "mixsup/runtime/arena.hpp"
#include "mixsup/runtime/frame_pool.hpp"
#include "mixsup/runtime/runtime_stats.hpp"

#include "stress.hpp"

namespace mixsup::runtime {
namespace {

using geometry::Point;

// A pool with its own arena and counters, as a host would set it up at start-up.
struct Fixture {
  explicit Fixture(const SlotPoolConfig& config) {
    MemoryPlan plan;
    EXPECT_EQ(FramePool::plan(plan, "frames", config), Status::ok);
    EXPECT_EQ(arena.allocate(plan), Status::ok);
    EXPECT_EQ(pool.bind(arena, "frames", config, counters), Status::ok);
  }
  // Acquires, writes `points` points whose x is the frame id, stamps and submits.
  void submit(std::uint64_t id, std::int64_t stamp_ns, std::uint32_t points = 3) {
    FrameSlot slot;
    ASSERT_EQ(pool.acquire(slot), Status::ok);
    for (std::uint32_t i = 0; i < points; ++i) {
      slot.push_back({static_cast<float>(id), static_cast<float>(i), 0.0F, 1.0F});
    }
    slot.header().id = id;
    slot.header().stamp_ns = stamp_ns;
    ASSERT_EQ(pool.submit(slot, stamp_ns), Status::ok);
    EXPECT_FALSE(slot.valid());
  }
  std::uint64_t take_id(std::int64_t now_ns) {
    FrameSlot slot;
    if (pool.take(now_ns, slot) != Status::ok) {
      return 0;
    }
    const std::uint64_t id = slot.header().id;
    EXPECT_EQ(pool.release(slot), Status::ok);
    return id;
  }

  Arena arena;
  QueueCounters counters;
  FramePool pool;
};

TEST(SlotPoolTest, ConfigIsValidated) {
  EXPECT_EQ(validate(SlotPoolConfig{3, 10, 1, 0, true}), Status::ok);
  EXPECT_EQ(validate(SlotPoolConfig{2, 10, 1, 0, true}), Status::invalid_argument);  // < depth+2
  EXPECT_EQ(validate(SlotPoolConfig{8, 10, 3, 0, true}), Status::invalid_argument);  // depth 3
  EXPECT_EQ(validate(SlotPoolConfig{8, 0, 2, 0, true}), Status::invalid_argument);   // no room
  EXPECT_EQ(validate(SlotPoolConfig{8, 1, 2, -1, true}), Status::invalid_argument);  // deadline
  // Skipping to the newest on a deep queue needs one slot more than FIFO.
  EXPECT_EQ(validate(SlotPoolConfig{6, 10, 4, 0, false}), Status::ok);
  EXPECT_EQ(validate(SlotPoolConfig{6, 10, 4, 0, true}), Status::invalid_argument);
  EXPECT_EQ(validate(SlotPoolConfig{7, 10, 4, 0, true}), Status::ok);
  MemoryPlan plan;
  EXPECT_EQ(FramePool::plan(plan, "f", SlotPoolConfig{2, 10, 1, 0, true}),
            Status::invalid_argument);
  EXPECT_TRUE(plan.regions().empty());
}

TEST(SlotPoolTest, PlanSizesEverySlotAndBindChecksTheArena) {
  const SlotPoolConfig config = frame_pool_config(1000, 0);
  MemoryPlan plan;
  ASSERT_EQ(FramePool::plan(plan, "frames", config), Status::ok);
  const Region* items = plan.find("frames.items");
  ASSERT_NE(items, nullptr);
  EXPECT_EQ(items->bytes, 3U * 1000U * sizeof(Point));  // 1000 points = 250 cache lines
  EXPECT_NE(plan.find("frames.headers"), nullptr);
  EXPECT_NE(plan.find("frames.ready"), nullptr);

  Arena arena;
  ASSERT_EQ(arena.allocate(plan), Status::ok);
  QueueCounters counters;
  FramePool pool;
  FrameSlot slot;
  EXPECT_EQ(pool.acquire(slot), Status::not_allocated);
  // A config bigger than the plan: the arena refuses, nothing is reallocated.
  EXPECT_EQ(pool.bind(arena, "frames", frame_pool_config(2000, 0), counters),
            Status::out_of_bounds);
  EXPECT_EQ(pool.bind(arena, "other", config, counters), Status::unknown_region);
  EXPECT_FALSE(pool.bound());
  ASSERT_EQ(pool.bind(arena, "frames", config, counters), Status::ok);
  EXPECT_EQ(pool.idle_slots(), 3U);

  // Slots are disjoint, cache-line aligned views of the items region.
  std::array<FrameSlot, 3> held;
  for (FrameSlot& s : held) {
    ASSERT_EQ(pool.acquire(s), Status::ok);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(s.storage().data()) % 64, 0U);
    EXPECT_EQ(s.capacity(), 1000U);
  }
  EXPECT_EQ(held[1].storage().data() - held[0].storage().data(), 1000);
  EXPECT_EQ(pool.acquire(slot), Status::no_free_slot);
  EXPECT_EQ(counters.dropped_no_slot.value(), 1U);
  for (FrameSlot& s : held) {
    ASSERT_EQ(pool.abandon(s), Status::ok);
  }
  EXPECT_EQ(pool.idle_slots(), 3U);
}

TEST(SlotPoolTest, DetectionSlotsOfAnotherItemType) {
  struct Detection {
    float box[7];
    float score;
    std::int32_t cls;
  };
  const SlotPoolConfig config{3, 50, 1, 0, true};
  MemoryPlan plan;
  ASSERT_EQ(DetectionPool<Detection>::plan(plan, "detections", config), Status::ok);
  // 36-byte records: slots are rounded up to 16 records so each starts on a cache line.
  EXPECT_EQ(DetectionPool<Detection>::stride(50), 64U);
  Arena arena;
  ASSERT_EQ(arena.allocate(plan), Status::ok);
  QueueCounters counters;
  DetectionPool<Detection> pool;
  ASSERT_EQ(pool.bind(arena, "detections", config, counters), Status::ok);
  SlotRef<Detection> a;
  SlotRef<Detection> b;
  ASSERT_EQ(pool.acquire(a), Status::ok);
  ASSERT_EQ(pool.acquire(b), Status::ok);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.storage().data()) % 64, 0U);
  a.push_back({{1, 2, 3, 4, 5, 6, 7}, 0.5F, 2});
  ASSERT_EQ(pool.submit(a, 10), Status::ok);
  ASSERT_EQ(pool.abandon(b), Status::ok);
  SlotRef<Detection> out;
  ASSERT_EQ(pool.take(10, out), Status::ok);
  ASSERT_EQ(out.items().size(), 1U);
  EXPECT_EQ(out.items()[0].cls, 2);
  EXPECT_EQ(out.items()[0].box[6], 7.0F);
  EXPECT_EQ(pool.release(out), Status::ok);
}

TEST(SlotPoolTest, MailboxKeepsOnlyTheLatestFrame) {
  Fixture f(frame_pool_config(16, 0));  // depth 1, 3 slots
  f.submit(1, 100);
  f.submit(2, 200);
  f.submit(3, 300);
  EXPECT_EQ(f.counters.dropped_queue_full.value(), 2U);  // 1 and 2, each replaced
  EXPECT_EQ(f.pool.waiting(), 1U);
  EXPECT_EQ(f.take_id(300), 3U);
  EXPECT_EQ(f.take_id(300), 0U);  // empty
  EXPECT_EQ(f.counters.submitted.value(), 3U);
  EXPECT_EQ(f.counters.taken.value(), 1U);
  EXPECT_EQ(f.pool.idle_slots(), 3U);
}

TEST(SlotPoolTest, DeepQueueDropsOldestAndFifoTakesInOrder) {
  Fixture f(SlotPoolConfig{6, 16, 4, 0, false});
  for (std::uint64_t id = 1; id <= 6; ++id) {
    f.submit(id, static_cast<std::int64_t>(id));
  }
  EXPECT_EQ(f.counters.dropped_queue_full.value(), 2U);  // 1 and 2: the oldest waiting
  for (std::uint64_t id = 3; id <= 6; ++id) {
    EXPECT_EQ(f.take_id(10), id);
  }
  EXPECT_EQ(f.take_id(10), 0U);
  EXPECT_EQ(f.counters.dropped_superseded.value(), 0U);
  EXPECT_EQ(f.pool.idle_slots(), 6U);
}

TEST(SlotPoolTest, NewestOnlySkipsOlderWaitingFrames) {
  Fixture f(SlotPoolConfig{7, 16, 4, 0, true});
  f.submit(1, 1);
  f.submit(2, 2);
  f.submit(3, 3);
  EXPECT_EQ(f.take_id(10), 3U);
  EXPECT_EQ(f.counters.dropped_superseded.value(), 2U);
  EXPECT_EQ(f.counters.dropped_queue_full.value(), 0U);
  EXPECT_EQ(f.pool.idle_slots(), 7U);
}

TEST(SlotPoolTest, FramesOlderThanTheDeadlineAreDroppedWhenDequeued) {
  constexpr std::int64_t kMs = 1'000'000;
  Fixture f(SlotPoolConfig{6, 16, 4, 10 * kMs, false});
  f.submit(1, 0);
  f.submit(2, 5 * kMs);
  f.submit(3, 12 * kMs);
  // At 16 ms: frame 1 is 16 ms old (stale), frame 2 is 11 ms old (stale), frame 3 is fresh.
  EXPECT_EQ(f.take_id(16 * kMs), 3U);
  EXPECT_EQ(f.counters.dropped_stale.value(), 2U);
  // Exactly at the deadline is still in time.
  f.submit(4, 20 * kMs);
  EXPECT_EQ(f.take_id(30 * kMs), 4U);
  f.submit(5, 20 * kMs);
  EXPECT_EQ(f.take_id(30 * kMs + 1), 0U);
  EXPECT_EQ(f.counters.dropped_stale.value(), 3U);
  EXPECT_EQ(f.pool.idle_slots(), 6U);
}

TEST(SlotPoolTest, PointsBeyondCapacityAreTruncatedAndCounted) {
  Fixture f(frame_pool_config(5, 0));
  FrameSlot slot;
  ASSERT_EQ(f.pool.acquire(slot), Status::ok);
  std::vector<Point> points(8);
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i] = {static_cast<float>(i), 0.0F, 0.0F, 0.0F};
  }
  EXPECT_EQ(slot.append(points), 5U);
  EXPECT_EQ(slot.header().count, 5U);
  EXPECT_EQ(slot.header().truncated, 3U);
  EXPECT_EQ(slot.items().back().x, 4.0F);  // the first points are kept
  EXPECT_FALSE(slot.push_back(points[0]));
  EXPECT_EQ(slot.header().truncated, 4U);
  ASSERT_EQ(f.pool.submit(slot, 0), Status::ok);
  EXPECT_EQ(f.counters.items_truncated.value(), 4U);

  // A fresh slot starts clear; set_count() after writing storage() directly truncates too.
  ASSERT_EQ(f.pool.acquire(slot), Status::ok);
  EXPECT_EQ(slot.header().count, 0U);
  EXPECT_EQ(slot.header().truncated, 0U);
  slot.set_count(12);
  EXPECT_EQ(slot.header().count, 5U);
  EXPECT_EQ(slot.header().truncated, 7U);
  ASSERT_EQ(f.pool.submit(slot, 0), Status::ok);
  EXPECT_EQ(f.counters.items_truncated.value(), 11U);
}

// A handle cannot be copied, so no stale second handle to a slot exists; a moved-from one is
// empty and refused.
static_assert(!std::is_copy_constructible_v<FrameSlot> && !std::is_copy_assignable_v<FrameSlot>);
static_assert(std::is_nothrow_move_constructible_v<FrameSlot>);

TEST(SlotPoolTest, HandlesThatAreNotHeldAreRefused) {
  Fixture f(frame_pool_config(4, 0));
  FrameSlot slot;
  EXPECT_EQ(f.pool.submit(slot, 0), Status::bad_slot);  // never acquired
  ASSERT_EQ(f.pool.acquire(slot), Status::ok);
  EXPECT_EQ(f.pool.release(slot), Status::bad_slot);  // held by the producer, not the consumer
  FrameSlot moved = std::move(slot);
  EXPECT_FALSE(slot.valid());                           // NOLINT(bugprone-use-after-move)
  EXPECT_EQ(f.pool.submit(slot, 0), Status::bad_slot);  // NOLINT(bugprone-use-after-move)
  ASSERT_EQ(f.pool.submit(moved, 0), Status::ok);
  EXPECT_FALSE(moved.valid());
  EXPECT_EQ(f.pool.submit(moved, 0), Status::bad_slot);  // already queued
  FrameSlot taken;
  ASSERT_EQ(f.pool.take(0, taken), Status::ok);
  FrameSlot other;
  other = std::move(taken);
  ASSERT_EQ(f.pool.release(other), Status::ok);
  EXPECT_EQ(f.pool.release(other), Status::bad_slot);  // double release
  EXPECT_EQ(f.pool.release(taken), Status::bad_slot);  // NOLINT(bugprone-use-after-move)
  EXPECT_EQ(f.pool.idle_slots(), 3U);
  EXPECT_EQ(f.counters.recycle_failed.value(), 0U);
}

// Producer and consumer run flat out; the test tracks who holds each slot with its own
// atomics: a slot held by both sides at once, or a frame whose points are not its own, fails.
// At the end every slot is idle again and the counters add up.
void stress(const SlotPoolConfig& config, std::uint64_t frames) {
  Fixture f(config);
  std::vector<std::atomic<int>> holders(config.slots);
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> conflicts{0};
  std::atomic<std::uint64_t> torn{0};
  std::atomic<std::int64_t> clock{0};  // the newest id submitted: stamps and "now" are ids

  std::thread producer([&] {
    std::uint32_t spins = 0;
    for (std::uint64_t id = 1; id <= frames; ++id) {
      FrameSlot slot;
      while (f.pool.acquire(slot) != Status::ok) {
        testing::backoff(spins);
      }
      if (holders[slot.index()].fetch_add(1) != 0) {
        conflicts.fetch_add(1);
      }
      const auto n = static_cast<std::uint32_t>(id % (config.capacity + 3));
      for (std::uint32_t i = 0; i < n; ++i) {
        slot.push_back({static_cast<float>(id % 65536), static_cast<float>(i), 0.0F, 0.0F});
      }
      slot.header().id = id;
      slot.header().stamp_ns = static_cast<std::int64_t>(id);
      holders[slot.index()].fetch_sub(1);
      if (f.pool.submit(slot, static_cast<std::int64_t>(id)) != Status::ok) {
        conflicts.fetch_add(1);
      }
      clock.store(static_cast<std::int64_t>(id), std::memory_order_relaxed);
      // Now and then let the consumer catch up, so both sides really interleave even where
      // the consumer is much slower (sanitizers, emulation): the waiting frame is then taken.
      if (id % 64 == 0) {
        while (f.pool.waiting() != 0) {
          testing::backoff(spins);
        }
      }
    }
    done.store(true, std::memory_order_release);
  });

  std::uint64_t last = 0;
  std::uint64_t out_of_order = 0;
  std::uint32_t spins = 0;
  for (;;) {
    FrameSlot slot;
    // With a deadline, frames more than `deadline` ids behind the newest submitted are stale.
    if (f.pool.take(clock.load(std::memory_order_relaxed), slot) != Status::ok) {
      if (done.load(std::memory_order_acquire) && f.pool.waiting() == 0) {
        break;
      }
      testing::backoff(spins);
      continue;
    }
    if (holders[slot.index()].fetch_add(1) != 0) {
      conflicts.fetch_add(1);
    }
    const SlotHeader& h = slot.header();
    if (h.id <= last) {
      ++out_of_order;
    }
    last = h.id;
    const std::uint32_t expected = static_cast<std::uint32_t>(h.id % (config.capacity + 3));
    if (h.count + h.truncated != expected) {
      torn.fetch_add(1);
    }
    for (const Point& p : slot.items()) {
      if (p.x != static_cast<float>(h.id % 65536)) {
        torn.fetch_add(1);
        break;
      }
    }
    holders[slot.index()].fetch_sub(1);
    if (f.pool.release(slot) != Status::ok) {
      conflicts.fetch_add(1);
    }
  }
  producer.join();

  EXPECT_EQ(conflicts.load(), 0U);
  EXPECT_EQ(torn.load(), 0U);
  EXPECT_EQ(out_of_order, 0U);
  EXPECT_EQ(f.pool.idle_slots(), config.slots);  // no slot lost, none duplicated
  const QueueCounts c = read(f.counters);
  EXPECT_EQ(c.submitted, frames);
  EXPECT_EQ(c.submitted, c.taken + c.dropped_queue_full + c.dropped_superseded + c.dropped_stale);
  EXPECT_EQ(c.dropped_no_slot, 0U);  // slots >= depth + 2 guarantees a free one
  EXPECT_GE(c.taken, frames / 64);
  EXPECT_EQ(last, frames);  // the newest frame is never lost
  std::printf("taken %llu, dropped: queue_full %llu, superseded %llu, stale %llu\n",
              static_cast<unsigned long long>(c.taken),
              static_cast<unsigned long long>(c.dropped_queue_full),
              static_cast<unsigned long long>(c.dropped_superseded),
              static_cast<unsigned long long>(c.dropped_stale));
}

TEST(SlotPoolStressTest, MailboxConservesSlots) {
  MIXSUP_REQUIRE_THREADS();
  stress(frame_pool_config(8, 0), 200'000);
}

TEST(SlotPoolStressTest, DeepFifoQueueWithDeadlineConservesSlots) {
  MIXSUP_REQUIRE_THREADS();
  stress(SlotPoolConfig{10, 8, 8, 3, false}, 200'000);
}

TEST(SlotPoolStressTest, DeepNewestOnlyQueueConservesSlots) {
  MIXSUP_REQUIRE_THREADS();
  stress(SlotPoolConfig{7, 8, 4, 0, true}, 200'000);
}

}  // namespace
}  // namespace mixsup::runtime
