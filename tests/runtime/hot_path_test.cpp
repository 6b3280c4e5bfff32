// The runtime's hot path takes no heap memory and no mutex: a producer thread (standing in for
// the DDS reader and writer) and a worker thread hand 1,000 frames and their detections through
// the frame and detection pools, record latencies and counters, and the interposed counters of
// both threads must read zero. Controls first: the counters see std::mutex, the allocator and
// a deliberately bad worker run through the very same harness.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/geometry/point.hpp"
#include "mixsup/runtime/arena.hpp"
#include "mixsup/runtime/frame_pool.hpp"
#include "mixsup/runtime/runtime_stats.hpp"
#include "mixsup/testing/alloc_counter.hpp"
#include "mixsup/testing/mutex_counter.hpp"

#include "stress.hpp"

namespace mixsup::runtime {
namespace {

using mixsup::testing::CountHeapCalls;
using mixsup::testing::CountMutexLocks;
using mixsup::testing::escape;

// Not skipped when the sanitizer owns the allocator and pthread (TSan): the harness then still
// runs both threads through the pools under the race detector; only the counts are not checked.
using HotPathTest = ::testing::Test;

bool any_counting() {
  return mixsup::testing::counting_available() || mixsup::testing::mutex_counting_available();
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Detection {
  float box[7];
  float score;
  std::int32_t cls;
};

struct Counts {
  std::uint64_t allocations = 0;
  std::uint64_t frees = 0;
  std::uint64_t locks = 0;
};

struct Sabotage {
  bool lock_mutex = false;  // the worker locks a std::mutex per frame
  bool allocate = false;    // the worker allocates a std::vector per frame
};

struct Result {
  Counts producer;
  Counts worker;
  std::uint64_t measured_frames = 0;
  Snapshot stats;
};

// Warm-up frames first (first touches, lazy symbol binding), then `frames` counted ones.
Result run(std::uint64_t warmup, std::uint64_t frames, Sabotage sabotage) {
  constexpr std::uint32_t kMaxPoints = 4096;
  constexpr std::uint32_t kMaxDetections = 64;
  const SlotPoolConfig frame_config = frame_pool_config(kMaxPoints, 1'000'000'000);
  const SlotPoolConfig detection_config{4, kMaxDetections, 2, 0, false};
  MemoryPlan plan;
  EXPECT_EQ(FramePool::plan(plan, "frames", frame_config), Status::ok);
  EXPECT_EQ(DetectionPool<Detection>::plan(plan, "detections", detection_config), Status::ok);
  Arena arena;
  EXPECT_EQ(arena.allocate(plan), Status::ok);
  auto stats = std::make_unique<RuntimeStats>();
  FramePool frames_pool;
  DetectionPool<Detection> detections_pool;
  EXPECT_EQ(frames_pool.bind(arena, "frames", frame_config, stats->frames), Status::ok);
  EXPECT_EQ(detections_pool.bind(arena, "detections", detection_config, stats->detections),
            Status::ok);

  // The sensor's points, made before anything is counted; every 5th frame is too big.
  std::vector<geometry::Point> cloud(kMaxPoints + 100);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud[i] = {static_cast<float>(i % 97), static_cast<float>(i % 13), 0.5F, 1.0F};
  }
  const std::uint64_t total = warmup + frames;
  std::atomic<std::uint64_t> worker_done{0};  // frames the worker has finished
  std::atomic<bool> stop{false};
  std::mutex sabotage_mutex;
  Result result;

  std::thread worker([&] {
    std::uint64_t processed = 0;
    auto loop = [&](std::uint64_t until) {
      while (processed < until) {
        FrameSlot frame;
        const std::int64_t t0 = now_ns();
        if (frames_pool.take(t0, frame) != Status::ok) {
          if (stop.load(std::memory_order_acquire)) {
            return;
          }
          std::this_thread::yield();
          continue;
        }
        stats->stage(Stage::queue_wait).record_span(frame.header().submit_ns, t0);
        float sum = 0.0F;
        for (const geometry::Point& p : frame.items()) {
          sum += p.x * p.intensity;
        }
        if (sabotage.lock_mutex) {
          const std::lock_guard<std::mutex> lock(sabotage_mutex);
          escape(&sum);
        }
        if (sabotage.allocate) {
          std::vector<float> scratch(16, sum);
          escape(scratch.data());
        }
        stats->stage(Stage::network).record_span(t0, now_ns());
        SlotRef<Detection> out;
        if (detections_pool.acquire(out) == Status::ok) {
          const auto n = static_cast<std::uint32_t>(frame.header().count % 80);  // may truncate
          for (std::uint32_t i = 0; i < n; ++i) {
            out.push_back({{sum, 0, 0, 4, 2, 1.5F, 0}, 0.9F, static_cast<std::int32_t>(i % 3)});
          }
          out.header().id = frame.header().id;
          out.header().stamp_ns = frame.header().stamp_ns;
          (void)detections_pool.submit(out, now_ns());
        }
        stats->stage(Stage::end_to_end).record_span(frame.header().stamp_ns, now_ns());
        (void)frames_pool.release(frame);
        stats->frames_processed.add();
        ++processed;
        worker_done.store(processed, std::memory_order_release);
      }
    };
    loop(warmup);
    {
      CountHeapCalls heap;
      CountMutexLocks locks;
      loop(total);
      result.worker = {heap.counts().allocations, heap.counts().frees, locks.locks()};
    }
    result.measured_frames = processed - warmup;
  });

  // The host: feeds frames and publishes (takes and releases) the detections.
  auto host = [&](std::uint64_t until) {
    std::uint64_t id = 0;
    while (worker_done.load(std::memory_order_acquire) < until) {
      FrameSlot frame;
      if (frames_pool.acquire(frame) == Status::ok) {
        const std::size_t n = ++id % 5 == 0 ? cloud.size() : 1000 + id % 1000;
        frame.append(std::span<const geometry::Point>(cloud).first(n));
        frame.header().id = id;
        frame.header().stamp_ns = now_ns();
        (void)frames_pool.submit(frame, now_ns());
      }
      SlotRef<Detection> dets;
      while (detections_pool.take(now_ns(), dets) == Status::ok) {
        (void)detections_pool.release(dets);
      }
      // Mostly paced to the worker; every 4th frame follows at once, so latest-wins replaces
      // waiting frames inside the counted loop too.
      for (int spin = 0; id % 4 != 0 && spin < 100 && frames_pool.waiting() != 0; ++spin) {
        std::this_thread::yield();
      }
    }
  };
  host(warmup);
  {
    CountHeapCalls heap;
    CountMutexLocks locks;
    host(total);
    result.producer = {heap.counts().allocations, heap.counts().frees, locks.locks()};
  }
  stop.store(true, std::memory_order_release);
  worker.join();
  result.stats = snapshot(*stats);
  return result;
}

TEST_F(HotPathTest, CountersSeeMutexesInThisThreadOnly) {
  MIXSUP_REQUIRE_THREADS();
  if (!mixsup::testing::mutex_counting_available()) {
    GTEST_SKIP() << "pthread is the sanitizer's in this build";
  }
  std::mutex m;
  std::uint64_t here = 0;
  std::uint64_t there = 0;
  {
    CountMutexLocks locks;
    m.lock();
    m.unlock();
    EXPECT_TRUE(m.try_lock());
    m.unlock();
    std::thread other([&] {
      CountMutexLocks other_locks;
      for (int i = 0; i < 5; ++i) {
        const std::lock_guard<std::mutex> g(m);
      }
      there = other_locks.locks();
    });
    other.join();
    here = locks.locks();
  }
  EXPECT_EQ(here, 2U);  // lock + try_lock; the other thread's locks are not ours
  EXPECT_EQ(there, 5U);
  {
    CountMutexLocks locks;
    here = locks.locks();
  }
  EXPECT_EQ(here, 0U);
}

TEST_F(HotPathTest, SabotagedWorkerIsCaught) {
  MIXSUP_REQUIRE_THREADS();
  if (!any_counting()) {
    GTEST_SKIP() << "the sanitizer owns the allocator and pthread in this build";
  }
  const Result r = run(50, 300, {true, true});
  ASSERT_EQ(r.measured_frames, 300U);
  if (mixsup::testing::mutex_counting_available()) {
    EXPECT_GE(r.worker.locks, 300U);
  }
  if (mixsup::testing::counting_available()) {
    EXPECT_GE(r.worker.allocations, 300U);
    EXPECT_GE(r.worker.frees, 300U);
  }
}

TEST_F(HotPathTest, ThousandFramesTakeNoHeapAndNoMutex) {
  MIXSUP_REQUIRE_THREADS();
  const Result r = run(100, 1000, {});
  ASSERT_EQ(r.measured_frames, 1000U);
  if (mixsup::testing::counting_available()) {
    EXPECT_EQ(r.worker.allocations, 0U);
    EXPECT_EQ(r.worker.frees, 0U);
    EXPECT_EQ(r.producer.allocations, 0U);
    EXPECT_EQ(r.producer.frees, 0U);
  }
  if (mixsup::testing::mutex_counting_available()) {
    EXPECT_EQ(r.worker.locks, 0U);
    EXPECT_EQ(r.producer.locks, 0U);
  }
  // The loop really ran the runtime's paths: frames processed, truncation and latencies
  // recorded, detections handed back.
  EXPECT_GE(r.stats.frames_processed, 1100U);
  EXPECT_GT(r.stats.points_over_capacity, 0U);
  EXPECT_GT(r.stats.frames.dropped_queue_full, 0U);
  EXPECT_GT(r.stats.detections.taken, 0U);
  EXPECT_GT(r.stats.detections.items_truncated, 0U);
  EXPECT_EQ(r.stats.latency[static_cast<std::size_t>(Stage::network)].count,
            r.stats.frames_processed);
  // Every frame is accounted for: processed, dropped by reason, or the one left waiting.
  EXPECT_LE(r.stats.frames.submitted - r.stats.frames.taken - r.stats.frames.dropped(), 1U);
  EXPECT_EQ(r.stats.frames.taken, r.stats.frames_processed);
  std::printf("frames: %s", format(r.stats).c_str());
}

}  // namespace
}  // namespace mixsup::runtime
