// The in-vehicle pipeline with the DEFAULT centerpoint-pillar config (random weights, scaled
// like detector_bench's) on one default synthetic 64-beam frame. Each run builds a fresh
// Pipeline, so its latency histograms hold that run's frames only; the counters are their
// p50 / p99 per stage (ms) and the arena size (MB). Targets (issue 6): end-to-end p99 <= 30 ms
// on one core, arena <= 64 MB. 100 frames per repetition (p99: the 2nd-slowest), 20 ms apart
// (untimed), like a sensor at ~25 Hz: a worker busy back to back under SCHED_FIFO would meet
// the kernel's RT throttle (950 ms per second), which adds ~50 ms to one frame in fifty.
//   BM_PipelineOneThread: the host thread submits, then processes the frame itself
//                         (process_one): the pipeline's own cost, one core.
//   BM_PipelineWorker:    the worker thread processes; the host submits and waits for the
//                         detections (adds the two hand-offs and the worker's wake-up).
// The histograms time wall clock: on a shared host other jobs' time slices land in them. With
// MIXSUP_BENCH_REALTIME=1 the host thread is pinned to core 0 and the worker (through its
// WorkerObserver::on_start, as a vehicle would) to core 1, both SCHED_FIFO, for the run.

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <pthread.h>
#include <random>
#include <sched.h>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include <benchmark/benchmark.h>

#include "mixsup/bench/table_reporter.hpp"
#include "mixsup/detectors/architecture.hpp"
#include "mixsup/runtime/pipeline.hpp"
#include "mixsup/sim/sensor.hpp"

namespace {

namespace det = mixsup::detectors;
namespace rt = mixsup::runtime;

bool realtime_requested() {
  const char* v = std::getenv("MIXSUP_BENCH_REALTIME");
  return v != nullptr && std::strcmp(v, "1") == 0;
}

// Pins the calling thread to `cpu` and makes it SCHED_FIFO; false (reported once) on failure.
bool make_realtime(unsigned cpu) {
  const unsigned n = std::thread::hardware_concurrency();
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(n == 0 ? 0 : cpu % n, &set);
  const sched_param fifo{10};
  if (pthread_setaffinity_np(pthread_self(), sizeof set, &set) != 0 ||
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) != 0) {
    static bool warned = false;
    if (!warned) {
      std::fprintf(stderr, "runtime_bench: could not pin / raise to SCHED_FIFO\n");
      warned = true;
    }
    return false;
  }
  return true;
}

// The host thread's realtime scope (restores policy and affinity at its end).
class Realtime {
 public:
  explicit Realtime(unsigned cpu) {
    if (!realtime_requested()) {
      return;
    }
    pthread_getschedparam(pthread_self(), &old_policy_, &old_param_);
    pthread_getaffinity_np(pthread_self(), sizeof old_set_, &old_set_);
    active_ = make_realtime(cpu);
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

// The worker thread ends with the run, so it needs no restoring.
class RealtimeWorker : public rt::WorkerObserver {
 public:
  void on_start() noexcept override {
    if (realtime_requested()) {
      (void)make_realtime(1);
    }
  }
};

constexpr std::chrono::milliseconds kFrameGap{20};

void gap(benchmark::State& state) {
  state.PauseTiming();
  std::this_thread::sleep_for(kFrameGap);
  state.ResumeTiming();
}

struct Model {
  Model() : graph(det::build_graph(config)) {
    std::mt19937_64 rng(7);
    for (const mixsup::nn::ParamSpec& p : graph.frozen_params()) {
      std::size_t count = 1;
      for (auto d : p.shape) {
        count *= static_cast<std::size_t>(d);
      }
      const std::size_t fan_in =
          p.shape.size() > 1 ? count / static_cast<std::size_t>(p.shape.back()) : 1;
      const double bound = std::sqrt(6.0 / static_cast<double>(fan_in));
      std::vector<float>& v = tensors[p.name];
      v.resize(count);
      for (float& x : v) {
        x = static_cast<float>((static_cast<double>(rng() >> 11) * 0x1.0p-53 * 2.0 - 1.0) *
                               (p.shape.size() > 1 ? bound : 0.01));
      }
    }
    frame = mixsup::sim::simulate_frame(mixsup::sim::preset("default"), {}, 3, "000003");
  }
  std::unique_ptr<rt::Pipeline> pipeline(rt::WorkerObserver* observer = nullptr) const {
    std::unique_ptr<rt::Pipeline> p;
    rt::PipelineConfig pc;
    pc.observer = observer;
    const rt::StartError e = rt::Pipeline::create(
        config, graph,
        [this](std::string_view name) -> std::span<const float> {
          const auto it = tensors.find(std::string(name));
          return it == tensors.end() ? std::span<const float>{}
                                     : std::span<const float>(it->second);
        },
        pc, p);
    if (!e.ok()) {
      throw std::runtime_error(e.message);
    }
    return p;
  }
  det::Config config{};
  mixsup::nn::Graph graph;
  std::unordered_map<std::string, std::vector<float>> tensors;
  mixsup::io::Frame frame;
};

const Model& model() {
  static const Model m;
  static const bool printed = [] {
    const std::unique_ptr<rt::Pipeline> p = m.pipeline();
    std::printf("default model: arena %.2f MB (%zu bytes), frame of %zu points; %s\n",
                static_cast<double>(p->arena().size()) * 1e-6, p->arena().size(),
                m.frame.points.size(), p->weights_note().c_str());
    return true;
  }();
  static_cast<void>(printed);
  return m;
}

void report(benchmark::State& state, const rt::Pipeline& p) {
  const rt::PipelineCounts c = p.counts();
  auto stage = [&](rt::Stage s, const char* key) {
    const rt::LatencySummary& l = c.base.latency[static_cast<std::size_t>(s)];
    state.counters[std::string(key) + "_p50_ms"] = static_cast<double>(l.p50_ns) * 1e-6;
    state.counters[std::string(key) + "_p99_ms"] = static_cast<double>(l.p99_ns) * 1e-6;
  };
  stage(rt::Stage::preprocess, "pre");
  stage(rt::Stage::network, "net");
  stage(rt::Stage::decode, "post");
  stage(rt::Stage::end_to_end, "e2e");
  state.counters["arena_MB"] = static_cast<double>(p.arena().size()) * 1e-6;
  state.counters["dets"] =
      c.base.frames_processed == 0
          ? 0.0
          : static_cast<double>(c.detections_out) / static_cast<double>(c.base.frames_processed);
}

void BM_PipelineOneThread(benchmark::State& state) {
  const Model& m = model();
  const std::unique_ptr<rt::Pipeline> p = m.pipeline();
  const Realtime realtime(0);
  std::uint64_t id = 0;
  for (auto _ : state) {
    if (p->submit_points(m.frame.points, ++id) != rt::Status::ok ||
        p->process_one() != rt::Status::ok) {
      state.SkipWithError("pipeline refused a frame");
      break;
    }
    rt::DetectionSlot slot;
    if (p->take_detections(slot) == rt::Status::ok) {
      (void)p->release_detections(slot);
    }
    gap(state);
  }
  report(state, *p);
}
BENCHMARK(BM_PipelineOneThread)->Unit(benchmark::kMillisecond)->Iterations(100);

void BM_PipelineWorker(benchmark::State& state) {
  const Model& m = model();
  RealtimeWorker observer;
  const std::unique_ptr<rt::Pipeline> p = m.pipeline(&observer);
  const Realtime realtime(0);
  if (!p->start().ok()) {
    state.SkipWithError("worker did not start");
    return;
  }
  std::uint64_t id = 0;
  for (auto _ : state) {
    while (p->submit_points(m.frame.points, ++id) != rt::Status::ok) {
      std::this_thread::yield();
    }
    rt::DetectionSlot slot;
    while (p->take_detections(slot) != rt::Status::ok) {
      if (p->stats().frames_processed.value() >= id) {
        (void)p->take_detections(slot);  // a failed frame publishes no set
        break;
      }
      std::this_thread::yield();
    }
    if (slot.valid()) {
      (void)p->release_detections(slot);
    }
    gap(state);
  }
  p->stop();
  report(state, *p);
}
BENCHMARK(BM_PipelineWorker)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(100);

}  // namespace

int main(int argc, char** argv) {
  return mixsup::bench::run_and_print_table(
      argc, argv, "runtime pipeline, default centerpoint-pillar config, one worker");
}
