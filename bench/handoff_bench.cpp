// The idle hand-off of the runtime (issue 19, section 4): a consumer thread that finds no frame
// blocks on the frame pool's Doorbell (a futex) until the producer's submit wakes it, instead
// of polling with 50 us sleeps as the worker did before. Two figures, each for both strategies
// side by side in one run:
//   *Wake*: submit -> the consumer holds the slot (the slot header's submit stamp to the
//     consumer's clock), with the consumer idle before every frame, as between sensor frames;
//     p50 / p99 / max over the run in the counters.
//   *Idle*: the consumer waits 1 s with nothing arriving; its context switches per second
//     (getrusage RUSAGE_THREAD), i.e. how often an idle worker wakes.
// On a busy 2-core machine the wake latency includes the scheduler's delay in running the
// woken thread; MIXSUP_BENCH_REALTIME is not used here (see ring_bench for pinned figures).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <sys/resource.h>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/runtime/arena.hpp"
#include "mixsup/runtime/frame_pool.hpp"
#include "mixsup/runtime/runtime_stats.hpp"

namespace {

using mixsup::runtime::FramePool;
using mixsup::runtime::FrameSlot;
using mixsup::runtime::Status;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

enum class Strategy { futex, poll_50us };

struct Pool {
  Pool() {
    const auto config = mixsup::runtime::frame_pool_config(16, 0);
    mixsup::runtime::MemoryPlan plan;
    ok = FramePool::plan(plan, "frames", config) == Status::ok &&
         arena.allocate(plan) == Status::ok &&
         pool.bind(arena, "frames", config, counters) == Status::ok;
  }
  mixsup::runtime::Arena arena;
  mixsup::runtime::QueueCounters counters;
  FramePool pool;
  bool ok = false;
};

// The consumer's idle step: what the worker does when take() found nothing.
void idle_step(Strategy s, FramePool& pool, std::uint32_t seen, std::uint32_t& idle) {
  if (s == Strategy::futex) {
    (void)pool.wait_ready(seen, 100'000'000);
    return;
  }
  // The worker's loop before this change: spin 64, yield 64, then 50 us sleeps.
  if (++idle < 64) {
    return;
  }
  if (idle < 128) {
    std::this_thread::yield();
  } else {
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
}

void consume(Strategy s, FramePool& pool, const std::atomic<bool>& stop,
             std::vector<std::int64_t>& latencies) {
  std::uint32_t idle = 0;
  while (!stop.load(std::memory_order_acquire)) {
    const std::uint32_t seen = pool.ready_sequence();
    FrameSlot slot;
    if (pool.take(now_ns(), slot) != Status::ok) {
      idle_step(s, pool, seen, idle);
      continue;
    }
    idle = 0;
    const std::int64_t t = now_ns();
    if (latencies.size() < latencies.capacity()) {
      latencies.push_back(t - slot.header().submit_ns);
    }
    (void)pool.release(slot);
  }
}

void BM_Wake(benchmark::State& state, Strategy s) {
  Pool p;
  if (!p.ok) {
    state.SkipWithError("pool set-up failed");
    return;
  }
  std::atomic<bool> stop{false};
  std::vector<std::int64_t> latencies;
  latencies.reserve(1 << 20);
  std::thread consumer([&] { consume(s, p.pool, stop, latencies); });
  for (auto _ : state) {
    // The consumer goes idle (asleep, or between polls) before each frame.
    std::this_thread::sleep_for(std::chrono::microseconds(500));
    FrameSlot slot;
    if (p.pool.acquire(slot) == Status::ok) {
      (void)p.pool.submit(slot, now_ns());
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  stop.store(true, std::memory_order_release);
  p.pool.wake_consumer();
  consumer.join();
  if (latencies.empty()) {
    state.SkipWithError("no frame reached the consumer");
    return;
  }
  std::sort(latencies.begin(), latencies.end());
  auto at = [&](double q) {
    return static_cast<double>(latencies[std::min(
               latencies.size() - 1,
               static_cast<std::size_t>(q * static_cast<double>(latencies.size())))]) *
           1e-3;
  };
  state.counters["p50_us"] = at(0.50);
  state.counters["p99_us"] = at(0.99);
  state.counters["max_us"] = static_cast<double>(latencies.back()) * 1e-3;
  state.counters["frames"] = static_cast<double>(latencies.size());
}
BENCHMARK_CAPTURE(BM_Wake, futex, Strategy::futex)->Iterations(2000)->UseRealTime();
BENCHMARK_CAPTURE(BM_Wake, poll_50us, Strategy::poll_50us)->Iterations(2000)->UseRealTime();

void BM_Idle(benchmark::State& state, Strategy s) {
  Pool p;
  if (!p.ok) {
    state.SkipWithError("pool set-up failed");
    return;
  }
  double switches_per_s = 0.0;
  for (auto _ : state) {
    std::atomic<bool> stop{false};
    std::atomic<long> switches{0};
    std::thread consumer([&] {
      rusage before{};
      getrusage(RUSAGE_THREAD, &before);
      const auto t0 = std::chrono::steady_clock::now();
      std::uint32_t idle = 0;
      while (!stop.load(std::memory_order_acquire)) {
        const std::uint32_t seen = p.pool.ready_sequence();
        FrameSlot slot;
        if (p.pool.take(now_ns(), slot) == Status::ok) {
          (void)p.pool.release(slot);
          continue;
        }
        idle_step(s, p.pool, seen, idle);
      }
      rusage after{};
      getrusage(RUSAGE_THREAD, &after);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      switches = static_cast<long>(static_cast<double>((after.ru_nvcsw - before.ru_nvcsw) +
                                                       (after.ru_nivcsw - before.ru_nivcsw)) /
                                   seconds);
    });
    std::this_thread::sleep_for(std::chrono::seconds(1));
    stop.store(true, std::memory_order_release);
    p.pool.wake_consumer();
    consumer.join();
    switches_per_s = static_cast<double>(switches.load());
  }
  state.counters["wakeups_per_s"] = switches_per_s;
}
BENCHMARK_CAPTURE(BM_Idle, futex, Strategy::futex)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(BM_Idle, poll_50us, Strategy::poll_50us)->Iterations(1)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(argc, argv, "handoff_bench");
}
