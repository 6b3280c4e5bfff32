#pragma once
// The in-vehicle pipeline: one frozen centerpoint-pillar model, one arena, two slot pools and a
// worker. Start-up (create) may allocate and fails with a message; after it nothing allocates,
// locks or throws:
//
//   host thread(s)                         worker (its own thread, or the host calling
//   acquire_frame -> fill -> submit_frame     process_one())
//        |                                   take newest frame -> preprocess (pillarise)
//        +-------- frame pool (latest wins) --> network -> postprocess (decode + NMS)
//   take_detections <- detection pool <------ detections into a slot, submit
//   release_detections
//
// Every stage goes through detectors::Inference, the class `mixsup detect` runs, on buffers
// carved from the arena: the runtime's detections equal the offline tool's by construction.
// The arena holds every per-frame buffer (pillar buffers, the graph's activation workspace,
// decode scratch, detections) and both pools; the weights stay in the memory-mapped weights
// file (or the caller's tensors), bound once.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <thread>

#include "mixsup/detectors/clean.hpp"
#include "mixsup/detectors/config.hpp"
#include "mixsup/detectors/decode.hpp"
#include "mixsup/detectors/inference.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/runtime/arena.hpp"
#include "mixsup/runtime/frame_pool.hpp"
#include "mixsup/runtime/memory_plan.hpp"
#include "mixsup/runtime/runtime_stats.hpp"
#include "mixsup/runtime/status.hpp"

namespace mixsup::runtime {

using Detection = detectors::Detection;
using DetectionSlot = SlotRef<Detection>;

// Called on the worker thread (the runtime's own, see start()): at its start (pin the core,
// raise the priority), around every processed frame, and before it exits. Must not throw.
class WorkerObserver {
 public:
  WorkerObserver() = default;
  WorkerObserver(const WorkerObserver&) = delete;
  WorkerObserver& operator=(const WorkerObserver&) = delete;
  virtual ~WorkerObserver() = default;
  virtual void on_start() noexcept {}
  virtual void before_frame() noexcept {}
  virtual void after_frame(std::uint64_t frames_processed) noexcept {
    static_cast<void>(frames_processed);
  }
  virtual void on_stop() noexcept {}
};

struct PipelineConfig {
  // Points per frame; more are truncated and counted. 0: the model config's
  // capacity.max_points. The network is planned at this capacity.
  std::int32_t max_points = 0;
  std::uint32_t frame_queue_depth = 1;      // waiting frames (power of two); 1 is a mailbox
  std::uint32_t frame_slots = 0;            // 0: the minimum (depth + 2, + 1 when deep)
  std::int64_t deadline_ns = 0;             // > 0: frames older than this when taken are dropped
  std::uint32_t detection_queue_depth = 2;  // detection sets waiting for the host
  std::uint32_t detection_slots = 4;        // >= detection_queue_depth + 2
  bool lock_memory = false;                 // mlock the arena (failure is reported, not fatal)
  std::size_t max_arena_bytes = 0;          // > 0: refuse a plan needing more, before allocating
  // The idle worker blocks (a futex, no polling) until a frame is submitted; this bounds one
  // wait, so it also bounds how long a stop request can go unseen if nothing wakes it.
  std::int64_t idle_wait_ns = 100'000'000;
  // The last step of every frame on the worker (detectors::clean_detections): min score,
  // class-agnostic duplicates, non-finite boxes, the cap per frame. The defaults change nothing
  // but drop non-finite detections; max_objects 0 is the model's post_max.
  detectors::CleanOptions output{};
  WorkerObserver* observer = nullptr;  // worker-thread hooks (not owned)
};

// A start-up failure: what went wrong, for a person.
struct StartError {
  Status status = Status::ok;
  std::string message;
  [[nodiscard]] bool ok() const noexcept { return status == Status::ok; }
};

// Counts the pipeline keeps beyond RuntimeStats (rejections of the pillariser by reason).
struct PipelineCounts {
  Snapshot base;  // frames in / processed / dropped by reason, slot truncation, latencies
  std::uint64_t points_in = 0;                    // points the pillariser saw
  std::uint64_t points_kept = 0;                  // points that reached the network
  std::uint64_t points_over_point_capacity = 0;   // pillariser: beyond max_points
  std::uint64_t points_over_pillar_capacity = 0;  // pillariser: in a pillar beyond max_pillars
  std::uint64_t frames_network_failed = 0;        // network or decode returned an error
  std::uint64_t frames_empty = 0;                 // frames with no point kept
  std::uint64_t detections_out = 0;               // detections written to detection slots
  // Dropped by the output step (PipelineConfig::output), by reason.
  std::uint64_t detections_non_finite = 0;   // a NaN or infinity in the score or box
  std::uint64_t detections_below_score = 0;  // under output.min_score
  std::uint64_t detections_duplicate = 0;    // another class's better detection at the place
  std::uint64_t detections_capped = 0;       // beyond output.max_objects
  std::uint64_t frames_capped = 0;           // frames that hit the cap
  // Blocking hand-off: futex sleeps of the idle worker, and of wait_detections() callers.
  std::uint64_t worker_sleeps = 0;
  std::uint64_t host_wait_sleeps = 0;
};

// Frozen tensors by name (an empty span: absent); spans must outlive the pipeline.
using TensorLookup = std::function<std::span<const float>(std::string_view)>;

class Pipeline {
 public:
  // From a loaded weights file: the pipeline takes the model (the mapping stays open as long as
  // the pipeline lives and the network reads its tensors in place).
  [[nodiscard]] static StartError create(model::FrozenDetector model, const PipelineConfig& config,
                                         std::unique_ptr<Pipeline>& out);
  // From a config, its graph and tensors the caller keeps alive (tests, benchmarks).
  [[nodiscard]] static StartError create(const detectors::Config& model_config, nn::Graph graph,
                                         const TensorLookup& tensors, const PipelineConfig& config,
                                         std::unique_ptr<Pipeline>& out);

  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // ---- host side (one producer thread)

  // A cleared frame slot: append points (beyond max_points: truncated, counted), set
  // header().id and header().stamp_ns (0: stamped at submit), then submit_frame.
  [[nodiscard]] Status acquire_frame(FrameSlot& slot) noexcept;
  [[nodiscard]] Status submit_frame(FrameSlot& slot) noexcept;
  // acquire + copy + submit in one call.
  [[nodiscard]] Status submit_points(std::span<const geometry::Point> points, std::uint64_t id,
                                     std::int64_t stamp_ns = 0) noexcept;

  // ---- host side (one consumer thread, may be the producer's)

  // The oldest waiting detection set (header: the frame's id and stamp, count).
  [[nodiscard]] Status take_detections(DetectionSlot& slot) noexcept;
  // take_detections, but when none waits, blocks (no polling, nothing allocated) until one is
  // submitted, wake_detection_waiter() is called, or timeout_ns passes: empty then.
  [[nodiscard]] Status wait_detections(DetectionSlot& slot, std::int64_t timeout_ns) noexcept;
  // Ends a wait_detections() early (any thread; e.g. a writer thread being stopped).
  void wake_detection_waiter() noexcept;
  [[nodiscard]] Status release_detections(DetectionSlot& slot) noexcept;

  // ---- worker

  // One frame, on the caller's thread: empty when none waits, invalid_argument while the
  // worker thread runs (the frame pool has one consumer). A frame that fails in the network is
  // counted and yields no detection set; the call still returns ok.
  [[nodiscard]] Status process_one() noexcept;
  // Starts / stops the worker thread (start-up and shut-down: these allocate and may block).
  [[nodiscard]] StartError start();
  void stop() noexcept;
  [[nodiscard]] bool running() const noexcept { return worker_.joinable(); }

  // ---- inspection (any thread)
  [[nodiscard]] PipelineCounts counts() const noexcept;
  // Futex sleeps the idle worker has entered (cheap: one relaxed load).
  [[nodiscard]] std::uint64_t worker_sleeps() const noexcept { return frames_.doorbell().sleeps(); }
  [[nodiscard]] const RuntimeStats& stats() const noexcept { return *stats_; }
  [[nodiscard]] const detectors::Config& model_config() const noexcept;
  [[nodiscard]] const PipelineConfig& config() const noexcept { return config_; }
  [[nodiscard]] const Arena& arena() const noexcept { return arena_; }
  [[nodiscard]] const nn::GraphPlan& graph_plan() const noexcept;
  // Where the weights live ("memory-mapped file <path>: N tensors, B bytes (not in the arena)").
  [[nodiscard]] const std::string& weights_note() const noexcept { return weights_note_; }
  // --print-plan: every arena region, the total, the weights' home and the graph's plan.
  [[nodiscard]] std::string format_plan() const;

 private:
  Pipeline() = default;
  [[nodiscard]] StartError build(const detectors::Config& model_config, nn::Graph graph,
                                 const TensorLookup& tensors, const PipelineConfig& config);
  [[nodiscard]] Status run_frame(FrameSlot& frame) noexcept;
  void worker_loop() noexcept;

  struct Extra {  // the PipelineCounts counters, bumped by the worker
    Counter points_in, points_kept, points_over_point_capacity, points_over_pillar_capacity;
    Counter frames_network_failed, frames_empty, detections_out;
    Counter detections_non_finite, detections_below_score, detections_duplicate, detections_capped,
        frames_capped;
  };

  PipelineConfig config_{};
  std::optional<model::FrozenDetector> model_;  // owns the weights mapping
  std::optional<detectors::Inference> inference_;
  Arena arena_;
  detectors::InferenceBuffers buffers_{};
  FramePool frames_;
  DetectionPool<Detection> detections_;
  std::unique_ptr<RuntimeStats> stats_ = std::make_unique<RuntimeStats>();
  std::unique_ptr<Extra> extra_ = std::make_unique<Extra>();
  std::string weights_note_;
  std::thread worker_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> worker_active_{false};
};

[[nodiscard]] std::int64_t steady_now_ns() noexcept;

// runtime::format(base) plus the pillariser's counts. Allocates: off the hot path.
[[nodiscard]] std::string format(const PipelineCounts& counts);

}  // namespace mixsup::runtime
