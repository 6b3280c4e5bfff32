// After warm-up, 1,000 frames through the pipeline's own worker thread take no heap memory and
// no mutex. The counting scopes open and close on the worker thread through WorkerObserver;
// the host thread (submitting frames, taking detections) is counted too. Positive control: an
// observer that allocates and locks inside the counted window is caught by the same harness.
// Paced: the host sends a frame only after the last one's detections came back (blocking in
// wait_detections), so the worker blocks between frames; its futex sleeps then happen only
// between frames, never inside one, and the blocking hand-off still takes no heap or mutex.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/model/detector_file.hpp"
#include "mixsup/runtime/pipeline.hpp"
#include "mixsup/testing/alloc_counter.hpp"
#include "mixsup/testing/mutex_counter.hpp"
#include "mixsup/testing/threads.hpp"

#include "pipeline_fixture.hpp"

namespace mixsup::runtime {
namespace {

using mixsup::testing::CountHeapCalls;
using mixsup::testing::CountMutexLocks;

constexpr std::uint64_t kWarmup = 100;
constexpr std::uint64_t kCounted = 1000;

// Opens the counting scopes on the worker after kWarmup frames, closes them after kCounted more.
class CountingObserver : public WorkerObserver {
 public:
  explicit CountingObserver(bool sabotage) : sabotage_(sabotage) {}

  void before_frame() noexcept override {
    if (pipeline != nullptr) {
      sleeps_at_frame_start_ = pipeline->worker_sleeps();
    }
  }

  void after_frame(std::uint64_t processed) noexcept override {
    if (pipeline != nullptr && counting_) {
      sleeps_inside_frames += pipeline->worker_sleeps() - sleeps_at_frame_start_;
    }
    if (processed == kWarmup) {
      heap_.emplace();
      locks_.emplace();
      counting_ = true;
      sleeps_at_window_start = pipeline != nullptr ? pipeline->worker_sleeps() : 0;
      return;
    }
    if (processed <= kWarmup || processed > kWarmup + kCounted) {
      return;
    }
    if (sabotage_) {  // what a careless stage would do per frame
      const std::lock_guard<std::mutex> lock(mutex_);
      std::vector<float> scratch(16, static_cast<float>(processed));
      mixsup::testing::escape(scratch.data());
    }
    if (processed == kWarmup + kCounted) {
      allocations = heap_->counts().allocations;
      frees = heap_->counts().frees;
      mutex_locks = locks_->locks();
      counting_ = false;
      sleeps_in_window =
          (pipeline != nullptr ? pipeline->worker_sleeps() : 0) - sleeps_at_window_start;
      heap_.reset();
      locks_.reset();
      done.store(true, std::memory_order_release);
    }
  }

  std::uint64_t allocations = 0;
  std::uint64_t frees = 0;
  std::uint64_t mutex_locks = 0;
  std::uint64_t sleeps_inside_frames = 0;  // worker futex sleeps between before and after
  std::uint64_t sleeps_at_window_start = 0;
  std::uint64_t sleeps_in_window = 0;
  std::atomic<bool> done{false};
  const Pipeline* pipeline = nullptr;  // set once created, before start()

 private:
  bool sabotage_;
  bool counting_ = false;
  std::uint64_t sleeps_at_frame_start_ = 0;
  std::mutex mutex_;
  std::optional<CountHeapCalls> heap_;
  std::optional<CountMutexLocks> locks_;
};

struct Result {
  std::uint64_t worker_allocations = 0, worker_frees = 0, worker_locks = 0;
  std::uint64_t host_allocations = 0, host_frees = 0, host_locks = 0;
  std::uint64_t sleeps_inside_frames = 0, sleeps_in_window = 0;
  PipelineCounts counts;
};

Result run(bool sabotage, bool paced = false,
           const detectors::Config& config = testing::tiny_config()) {
  const std::filesystem::path path = testing::write_random_weights(config, "hot-path", 5);
  model::FrozenDetector model;
  EXPECT_TRUE(model::load_frozen_detector(path, model).ok());
  std::filesystem::remove(path);  // the mapping stays valid
  CountingObserver observer(sabotage);
  PipelineConfig pc;
  pc.observer = &observer;
  // The node's output step with every part switched on, the cap below post_max (16).
  pc.output = {
      .min_score = 0.5F, .duplicate_distance = 0.5F, .duplicate_iou = 0.3F, .max_objects = 3};
  if (config.architecture == detectors::Architecture::anchor_pillar || config.refine.enabled) {
    // Random anchor logits start at the 0.01 prior; a two-stage score is the geometric mean
    // of a low first-stage score and a random second-stage one.
    pc.output.min_score = 0.05F;
  }
  std::unique_ptr<Pipeline> p;
  const StartError e = Pipeline::create(std::move(model), pc, p);
  EXPECT_TRUE(e.ok()) << e.message;
  if (!p) {
    return {};
  }
  // Frames made before anything is counted; every 7th is over capacity, every 11th all NaN.
  std::vector<std::vector<geometry::Point>> frames;
  for (std::uint64_t f = 0; f < 16; ++f) {
    frames.push_back(testing::synthetic_frame(f, f % 7 == 0 ? 3000 : 500 + 80 * f));
    if (f % 11 == 0) {
      for (std::size_t i = 0; i < frames.back().size(); i += 2) {
        frames.back()[i].z = std::numeric_limits<float>::quiet_NaN();
      }
    }
  }
  observer.pipeline = p.get();
  EXPECT_TRUE(p->start().ok());
  Result r;
  // Keeps one frame waiting whenever the worker is busy, so the worker never idles (on a
  // loaded 2-core host an idle worker's wake-ups dominate the run time); every 4th frame is
  // sent regardless, so latest-wins replaces waiting frames inside the counted window too.
  auto paced_host = [&](std::uint64_t until) {
    std::uint64_t id = p->stats().frames.submitted.value();
    while (!observer.done.load(std::memory_order_acquire) &&
           p->stats().frames_processed.value() < until) {
      // A pause, as between sensor frames: without it the host, woken by the detections, can
      // pre-empt the worker and submit the next frame before the worker looks for one.
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      (void)p->submit_points(frames[id % frames.size()], id);
      ++id;
      DetectionSlot slot;
      for (int tries = 0; tries < 100; ++tries) {  // a frame fails only if rejected whole
        if (p->wait_detections(slot, 10'000'000) == Status::ok) {
          (void)p->release_detections(slot);
          break;
        }
        if (p->stats().frames_processed.value() >= id) {
          break;
        }
      }
    }
  };
  auto fast_host = [&](std::uint64_t until) {
    std::uint64_t id = p->stats().frames.submitted.value();
    const QueueCounters& q = p->stats().frames;
    while (!observer.done.load(std::memory_order_acquire) &&
           p->stats().frames_processed.value() < until) {
      const std::uint64_t gone = q.taken.value() + q.dropped_queue_full.value() +
                                 q.dropped_superseded.value() + q.dropped_stale.value();
      if (q.submitted.value() <= gone || id % 4 == 0) {
        (void)p->submit_points(frames[id % frames.size()], id);
        ++id;
      } else {
        std::this_thread::yield();
      }
      DetectionSlot slot;
      while (p->take_detections(slot) == Status::ok) {
        (void)p->release_detections(slot);
      }
    }
  };
  auto host = [&](std::uint64_t until) { paced ? paced_host(until) : fast_host(until); };
  host(kWarmup);
  {
    CountHeapCalls heap;
    CountMutexLocks locks;
    host(kWarmup + kCounted + 1);
    r.host_allocations = heap.counts().allocations;
    r.host_frees = heap.counts().frees;
    r.host_locks = locks.locks();
  }
  p->stop();
  EXPECT_TRUE(observer.done.load());
  r.worker_allocations = observer.allocations;
  r.worker_frees = observer.frees;
  r.worker_locks = observer.mutex_locks;
  r.sleeps_inside_frames = observer.sleeps_inside_frames;
  r.sleeps_in_window = observer.sleeps_in_window;
  r.counts = p->counts();
  return r;
}

TEST(PipelineHotPathTest, SabotagedObserverIsCaughtOnTheWorkerThread) {
  MIXSUP_REQUIRE_THREADS();
  if (!mixsup::testing::counting_available() && !mixsup::testing::mutex_counting_available()) {
    GTEST_SKIP() << "the sanitizer owns the allocator and pthread in this build";
  }
  const Result r = run(true);
  if (mixsup::testing::counting_available()) {
    EXPECT_GE(r.worker_allocations, kCounted);
    EXPECT_GE(r.worker_frees, kCounted);
  }
  if (mixsup::testing::mutex_counting_available()) {
    EXPECT_GE(r.worker_locks, kCounted);
  }
}

TEST(PipelineHotPathTest, ThousandFramesOnTheWorkerTakeNoHeapAndNoMutex) {
  MIXSUP_REQUIRE_THREADS();
  const Result r = run(false);
  if (mixsup::testing::counting_available()) {
    EXPECT_EQ(r.worker_allocations, 0U);
    EXPECT_EQ(r.worker_frees, 0U);
    EXPECT_EQ(r.host_allocations, 0U);
    EXPECT_EQ(r.host_frees, 0U);
  }
  if (mixsup::testing::mutex_counting_available()) {
    EXPECT_EQ(r.worker_locks, 0U);
    EXPECT_EQ(r.host_locks, 0U);
  }
  // The counted frames exercised the real paths: network, detections, truncation, rejection.
  const PipelineCounts& c = r.counts;
  EXPECT_GE(c.base.frames_processed, kWarmup + kCounted);
  EXPECT_EQ(c.base.latency[static_cast<std::size_t>(Stage::network)].count,
            c.base.frames_processed);
  EXPECT_GT(c.detections_out, 0U);
  EXPECT_GT(c.base.points_over_capacity, 0U);
  EXPECT_GT(c.base.points_out_of_range, 0U);
  EXPECT_GT(c.base.points_nan_inf, 0U);
  EXPECT_EQ(c.frames_network_failed, 0U);
  EXPECT_GT(c.detections_duplicate, 0U);  // the output step's suppression and cap ran
  EXPECT_GT(c.frames_capped, 0U);
  std::printf("%s", format(c).c_str());
}

TEST(PipelineHotPathTest, PacedFramesBlockBetweenFramesWithoutHeapOrMutex) {
  MIXSUP_REQUIRE_THREADS();
  const Result r = run(false, true);
  if (mixsup::testing::counting_available()) {
    EXPECT_EQ(r.worker_allocations, 0U);
    EXPECT_EQ(r.host_allocations, 0U);
  }
  if (mixsup::testing::mutex_counting_available()) {
    EXPECT_EQ(r.worker_locks, 0U);
    EXPECT_EQ(r.host_locks, 0U);
  }
  // The worker did block (the futex path ran in the window), never inside a frame.
  EXPECT_GE(r.sleeps_in_window, kCounted / 10);
  EXPECT_EQ(r.sleeps_inside_frames, 0U);
  EXPECT_GE(r.counts.base.frames_processed, kWarmup + kCounted);
  EXPECT_GT(r.counts.host_wait_sleeps, 0U);  // and so did the host's wait_detections
  std::printf("worker sleeps in the %llu counted frames: %llu; host waits slept %llu times\n",
              static_cast<unsigned long long>(kCounted),
              static_cast<unsigned long long>(r.sleeps_in_window),
              static_cast<unsigned long long>(r.counts.host_wait_sleeps));
}

// Another model's frames on the worker: no heap call or mutex on either side, frames served.
void expect_clean_worker(const Result& r) {
  if (mixsup::testing::counting_available()) {
    EXPECT_EQ(r.worker_allocations, 0U);
    EXPECT_EQ(r.worker_frees, 0U);
    EXPECT_EQ(r.host_allocations, 0U);
    EXPECT_EQ(r.host_frees, 0U);
  }
  if (mixsup::testing::mutex_counting_available()) {
    EXPECT_EQ(r.worker_locks, 0U);
    EXPECT_EQ(r.host_locks, 0U);
  }
  const PipelineCounts& c = r.counts;
  EXPECT_GE(c.base.frames_processed, kWarmup + kCounted);
  EXPECT_EQ(c.frames_network_failed, 0U);
  EXPECT_GT(c.detections_out, 0U);
  std::printf("%s", format(c).c_str());
}

// The anchor family's decoder (every anchor a candidate, residual decoding, per-class NMS) on
// the same worker: the same proof.
TEST(PipelineHotPathTest, AnchorPillarFramesOnTheWorkerTakeNoHeapAndNoMutex) {
  MIXSUP_REQUIRE_THREADS();
  expect_clean_worker(run(false, false, testing::tiny_anchor_config()));
}

// A two-stage model: decode, then RoI pooling (grid and points), the refine graph and its
// decoding on the same worker, sized by K and the point cap: the same proof.
TEST(PipelineHotPathTest, TwoStageFramesOnTheWorkerTakeNoHeapAndNoMutex) {
  MIXSUP_REQUIRE_THREADS();
  expect_clean_worker(run(false, false, testing::tiny_two_stage_config()));
}

}  // namespace
}  // namespace mixsup::runtime
