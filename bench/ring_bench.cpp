// Hand-off latency between two threads: a token goes out through one lock-free ring and comes
// back through another (the runtime's round trip: reader -> worker -> writer), measured per
// round trip on the benchmark thread. Also the full pool cycle the runtime does per frame
// (acquire, submit, take, detections back, release) and one-way ring throughput.
// Both threads spin (with the CPU's pause hint) and yield only after long waits. On a busy
// machine a hand-off then waits for the partner's next time slice and the figures measure the
// scheduler, not the ring: with MIXSUP_BENCH_REALTIME=1 the two threads are pinned to
// different cores and run SCHED_FIFO (as a vehicle's worker threads would), which measures the
// hand-off itself even while other jobs keep the cores busy (for the few seconds of the run).

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/runtime/arena.hpp"
#include "mixsup/runtime/frame_pool.hpp"
#include "mixsup/runtime/runtime_stats.hpp"
#include "mixsup/runtime/spsc_ring.hpp"

namespace {

using mixsup::runtime::Status;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

bool realtime_requested() {
  const char* v = std::getenv("MIXSUP_BENCH_REALTIME");
  return v != nullptr && std::strcmp(v, "1") == 0;
}

// With MIXSUP_BENCH_REALTIME=1: pins the calling thread to `cpu` and makes it SCHED_FIFO for
// the guard's lifetime. Failures are reported once and the benchmark runs unpinned.
class Realtime {
 public:
  explicit Realtime(unsigned cpu) {
    if (!realtime_requested()) {
      return;
    }
    const unsigned n = std::thread::hardware_concurrency();
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(n == 0 ? 0 : cpu % n, &set);
    pthread_getschedparam(pthread_self(), &old_policy_, &old_param_);
    pthread_getaffinity_np(pthread_self(), sizeof old_set_, &old_set_);
    const sched_param fifo{10};
    if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0 ||
        pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) != 0) {
      static bool warned = false;
      if (!warned) {
        std::fprintf(stderr, "ring_bench: could not pin / raise to SCHED_FIFO\n");
        warned = true;
      }
      return;
    }
    active_ = true;
  }
  ~Realtime() {
    if (active_) {
      pthread_setschedparam(pthread_self(), old_policy_, &old_param_);
      pthread_setaffinity_np(pthread_self(), sizeof old_set_, &old_set_);
    }
  }
  Realtime(const Realtime&) = delete;
  Realtime& operator=(const Realtime&) = delete;

 private:
  bool active_ = false;
  int old_policy_ = SCHED_OTHER;
  sched_param old_param_{};
  cpu_set_t old_set_{};
};

// Spins a while, then yields, so a descheduled partner thread can run on a 2-core machine.
struct Waiter {
  std::uint32_t spins = 0;
  void wait() {
    if (++spins < 4096) {
      cpu_relax();
    } else {
      spins = 0;
      std::this_thread::yield();
    }
  }
};

void BM_RingRoundTrip(benchmark::State& state) {
  std::vector<std::uint64_t> out_cells(64);
  std::vector<std::uint64_t> back_cells(64);
  mixsup::runtime::SpscRing<std::uint64_t> out;
  mixsup::runtime::SpscRing<std::uint64_t> back;
  if (out.bind(out_cells) != Status::ok || back.bind(back_cells) != Status::ok) {
    state.SkipWithError("bind failed");
    return;
  }
  std::atomic<bool> stop{false};
  const Realtime rt(0);
  std::thread echo([&] {
    const Realtime partner_rt(1);
    Waiter w;
    std::uint64_t v = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      if (out.try_pop(v)) {
        while (!back.try_push(v)) {
          w.wait();
        }
      } else {
        w.wait();
      }
    }
  });
  std::uint64_t seq = 0;
  std::uint64_t wrong = 0;
  for (auto _ : state) {
    while (!out.try_push(seq)) {
      cpu_relax();
    }
    std::uint64_t v = 0;
    Waiter w;
    while (!back.try_pop(v)) {
      w.wait();
    }
    wrong += v != seq ? 1U : 0U;
    ++seq;
  }
  stop.store(true);
  echo.join();
  if (wrong != 0) {
    state.SkipWithError("token mismatch");
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RingRoundTrip)->UseRealTime();

struct Detection {
  float box[7];
  float score;
  std::int32_t cls;
};

// One frame slot out to a worker thread and one detection slot back, through the real pools.
void BM_PoolRoundTrip(benchmark::State& state) {
  using namespace mixsup::runtime;
  const SlotPoolConfig frame_config = frame_pool_config(1024, 0);
  const SlotPoolConfig detection_config{4, 64, 2, 0, false};
  MemoryPlan plan;
  Arena arena;
  RuntimeStats stats;
  FramePool frames;
  DetectionPool<Detection> detections;
  if (FramePool::plan(plan, "frames", frame_config) != Status::ok ||
      DetectionPool<Detection>::plan(plan, "detections", detection_config) != Status::ok ||
      arena.allocate(plan) != Status::ok ||
      frames.bind(arena, "frames", frame_config, stats.frames) != Status::ok ||
      detections.bind(arena, "detections", detection_config, stats.detections) != Status::ok) {
    state.SkipWithError("set-up failed");
    return;
  }
  std::atomic<bool> stop{false};
  const Realtime rt(0);
  std::thread worker([&] {
    const Realtime partner_rt(1);
    Waiter w;
    while (!stop.load(std::memory_order_relaxed)) {
      FrameSlot frame;
      if (frames.take(0, frame) != Status::ok) {
        w.wait();
        continue;
      }
      SlotRef<Detection> out;
      while (detections.acquire(out) != Status::ok) {
        w.wait();
      }
      out.header().id = frame.header().id;
      (void)detections.submit(out, 0);
      (void)frames.release(frame);
    }
  });
  std::uint64_t id = 0;
  std::uint64_t wrong = 0;
  const mixsup::geometry::Point p{1.0F, 2.0F, 3.0F, 4.0F};
  for (auto _ : state) {
    FrameSlot frame;
    while (frames.acquire(frame) != Status::ok) {
      cpu_relax();
    }
    frame.push_back(p);
    frame.header().id = ++id;
    (void)frames.submit(frame, 0);
    SlotRef<Detection> dets;
    Waiter w;
    while (detections.take(0, dets) != Status::ok) {
      w.wait();
    }
    wrong += dets.header().id != id ? 1U : 0U;
    (void)detections.release(dets);
  }
  stop.store(true);
  worker.join();
  if (wrong != 0) {
    state.SkipWithError("id mismatch");
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoolRoundTrip)->UseRealTime();

// One-way: a producer thread streams indices, the benchmark thread pops them.
void BM_RingThroughput(benchmark::State& state) {
  std::vector<std::uint32_t> cells(1024);
  mixsup::runtime::SpscRing<std::uint32_t> ring;
  if (ring.bind(cells) != Status::ok) {
    state.SkipWithError("bind failed");
    return;
  }
  std::atomic<bool> stop{false};
  const Realtime rt(0);
  std::thread producer([&] {
    const Realtime partner_rt(1);
    Waiter w;
    std::uint32_t i = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      if (ring.try_push(i)) {
        ++i;
      } else {
        w.wait();
      }
    }
  });
  std::uint32_t expected = 0;
  std::uint64_t wrong = 0;
  for (auto _ : state) {
    std::uint32_t v = 0;
    Waiter w;
    while (!ring.try_pop(v)) {
      w.wait();
    }
    wrong += v != expected++ ? 1U : 0U;
  }
  stop.store(true);
  producer.join();
  if (wrong != 0) {
    state.SkipWithError("order broken");
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RingThroughput)->UseRealTime();

// The hardware floor under any two-thread hand-off: one cache line bounced between the cores
// (the benchmark thread writes odd values, the partner answers with the next even one), so a
// round trip is exactly two line transfers. A ring round trip moves at least twice that
// (an index line and a slot line each way).
void BM_CacheLinePingPong(benchmark::State& state) {
  alignas(64) std::atomic<std::uint64_t> line{0};
  std::atomic<bool> stop{false};
  const Realtime rt(0);
  std::thread partner([&] {
    const Realtime partner_rt(1);
    Waiter w;
    while (!stop.load(std::memory_order_relaxed)) {
      const std::uint64_t v = line.load(std::memory_order_acquire);
      if (v % 2 == 1) {
        line.store(v + 1, std::memory_order_release);
      } else {
        w.wait();
      }
    }
  });
  std::uint64_t v = 0;
  for (auto _ : state) {
    line.store(v + 1, std::memory_order_release);
    Waiter w;
    while (line.load(std::memory_order_acquire) != v + 2) {
      w.wait();
    }
    v += 2;
  }
  stop.store(true);
  partner.join();
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CacheLinePingPong)->UseRealTime();

// The ring's own cost without a second thread: push then pop on one core, no cache line moves.
// The floor under the round trip, and the one figure a busy machine barely disturbs.
void BM_RingPushPopOneThread(benchmark::State& state) {
  std::vector<std::uint64_t> cells(64);
  mixsup::runtime::SpscRing<std::uint64_t> ring;
  if (ring.bind(cells) != Status::ok) {
    state.SkipWithError("bind failed");
    return;
  }
  std::uint64_t seq = 0;
  std::uint64_t v = 0;
  for (auto _ : state) {
    const bool pushed = ring.try_push(seq++);
    const bool popped = ring.try_pop(v);
    benchmark::DoNotOptimize(pushed);
    benchmark::DoNotOptimize(popped);
    benchmark::DoNotOptimize(v);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RingPushPopOneThread);

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(argc, argv, "ring_bench");
}
