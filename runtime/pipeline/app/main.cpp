// mixsup-runtime: starts the in-vehicle pipeline from a frozen-weights file. --print-plan shows
// the arena's layout and the network's activation plan; --bench-frames runs frames of a
// KITTI-layout data set through the worker thread, one at a time, and prints the latency table
// and the counters. (The DDS node drives the same Pipeline API.)

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <exception>
#include <memory>
#include <pthread.h>
#include <sched.h>
#include <string>
#include <thread>
#include <vector>

#include "mixsup/kitti/dataset.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/runtime/pipeline.hpp"

namespace {

namespace rt = mixsup::runtime;

// --realtime: the worker pins itself to the last core and runs SCHED_FIFO, as in the vehicle;
// otherwise a loaded host's time slices show up in the latencies.
class RealtimeWorker : public rt::WorkerObserver {
 public:
  void on_start() noexcept override {
    const unsigned n = std::thread::hardware_concurrency();
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(n == 0 ? 0 : n - 1, &set);
    const sched_param fifo{10};
    ok.store(pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0 &&
             pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) == 0);
  }
  std::atomic<bool> ok{false};
};

struct Args {
  std::string weights;
  bool print_plan = false;
  std::size_t bench_frames = 0;
  std::string data;
  std::int32_t max_points = 0;
  bool lock_memory = false;
  bool realtime = false;
};

int bench(rt::Pipeline& p, const Args& a) {
  std::vector<std::string> ids = mixsup::kitti::list_frames(a.data);
  if (ids.empty()) {
    std::fprintf(stderr, "mixsup-runtime: %s holds no frames\n", a.data.c_str());
    return 1;
  }
  // Frames are read before the clock starts: the bench times the pipeline, not the disk.
  const std::size_t distinct = ids.size() < a.bench_frames ? ids.size() : a.bench_frames;
  std::vector<mixsup::io::Frame> frames;
  frames.reserve(distinct);
  for (std::size_t i = 0; i < distinct; ++i) {
    frames.push_back(mixsup::kitti::read_frame(a.data, ids[i]));
  }
  if (const rt::StartError e = p.start(); !e.ok()) {
    std::fprintf(stderr, "mixsup-runtime: %s\n", e.message.c_str());
    return 1;
  }
  std::size_t detections = 0;
  for (std::size_t i = 0; i < a.bench_frames; ++i) {
    const mixsup::io::Frame& f = frames[i % frames.size()];
    while (p.submit_points(f.points, i + 1) != rt::Status::ok) {
      std::this_thread::yield();
    }
    // One frame in flight at a time: each frame's latency is the pipeline's alone.
    rt::DetectionSlot slot;
    while (p.take_detections(slot) != rt::Status::ok) {
      if (p.stats().frames_processed.value() > i) {
        // Processed: its set (submitted before the count) is there, unless the frame failed.
        (void)p.take_detections(slot);
        break;
      }
      std::this_thread::yield();
    }
    if (slot.valid()) {
      detections += slot.items().size();
      (void)p.release_detections(slot);
    }
  }
  p.stop();
  std::printf("%zu frames (%zu distinct from %s), %zu detections\n", a.bench_frames, frames.size(),
              a.data.c_str(), detections);
  if (a.realtime) {
    const auto* w = dynamic_cast<const RealtimeWorker*>(p.config().observer);
    std::printf("worker: %s\n", w != nullptr && w->ok.load()
                                    ? "pinned to the last core, SCHED_FIFO"
                                    : "could not pin / raise to SCHED_FIFO");
  }
  std::printf("%s", rt::format(p.counts()).c_str());
  return 0;
}

int run(const Args& a) {
  mixsup::model::FrozenDetector model;
  if (const mixsup::weights::Error e = mixsup::model::load_frozen_detector(a.weights, model);
      !e.ok()) {
    std::fprintf(stderr, "mixsup-runtime: cannot load weights: %s\n", e.message().c_str());
    return 1;
  }
  rt::PipelineConfig config;
  config.max_points = a.max_points;
  config.lock_memory = a.lock_memory;
  RealtimeWorker realtime;
  if (a.realtime) {
    config.observer = &realtime;
  }
  std::unique_ptr<rt::Pipeline> p;
  if (const rt::StartError e = rt::Pipeline::create(std::move(model), config, p); !e.ok()) {
    std::fprintf(stderr, "mixsup-runtime: %s: %s\n", a.weights.c_str(), e.message.c_str());
    return 1;
  }
  if (a.print_plan) {
    std::printf("%s", p->format_plan().c_str());
  }
  if (a.bench_frames > 0) {
    return bench(*p, a);
  }
  if (!a.print_plan) {
    std::printf("loaded %s: arena %zu bytes; nothing else asked (see --help)\n", a.weights.c_str(),
                p->arena().size());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("mixsup-runtime: the fixed-memory, lock-free inference pipeline");
  Args a;
  app.add_option("--weights", a.weights, "Frozen weights file (mixsup train / export)")->required();
  app.add_flag("--print-plan", a.print_plan,
               "Print every arena region (name, bytes, offset), the total, where the weights "
               "live and the network's activation plan");
  app.add_option("--bench-frames", a.bench_frames,
                 "Run this many frames of --data through the worker and print latencies");
  app.add_option("--data", a.data, "Data set folder (KITTI layout) for --bench-frames");
  app.add_option("--max-points", a.max_points,
                 "Points per frame (default: the model's capacity); more are truncated");
  app.add_flag("--mlock", a.lock_memory, "mlock the arena (a failure is reported, not fatal)");
  app.add_flag("--realtime", a.realtime,
               "Pin the worker to the last core and run it SCHED_FIFO (--bench-frames)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (a.bench_frames > 0 && a.data.empty()) {
    std::fprintf(stderr, "mixsup-runtime: --bench-frames needs --data DIR\n");
    return 1;
  }
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mixsup-runtime: %s\n", e.what());
    return 1;
  }
}
