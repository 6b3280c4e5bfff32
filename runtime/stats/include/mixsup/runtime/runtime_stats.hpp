#pragma once
// Everything the runtime counts and times, readable from any thread while the runtime runs:
// the frame and detection pools' queue counters, the points rejected by reason, and one
// latency histogram per stage. A Snapshot is a plain copy for printing or publishing.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "mixsup/runtime/counter.hpp"
#include "mixsup/runtime/latency_histogram.hpp"

namespace mixsup::runtime {

// What a slot pool counts (runtime/concurrency's SlotPool updates these).
struct QueueCounters {
  Counter submitted;           // slots handed to the consumer side
  Counter taken;               // slots the consumer took for processing
  Counter dropped_queue_full;  // the oldest waiting slot, reclaimed by the producer (latest wins)
  Counter dropped_superseded;  // waiting slots the consumer skipped for a newer one
  Counter dropped_stale;       // older than the deadline when dequeued
  Counter dropped_no_slot;     // the producer found no free slot (a pool sized too small)
  Counter items_truncated;     // items beyond a slot's capacity (points or detections)
  Counter recycle_failed;      // a slot that found the free ring full (a broken pool: lost)
};

struct QueueCounts {
  std::uint64_t submitted = 0;
  std::uint64_t taken = 0;
  std::uint64_t dropped_queue_full = 0;
  std::uint64_t dropped_superseded = 0;
  std::uint64_t dropped_stale = 0;
  std::uint64_t dropped_no_slot = 0;
  std::uint64_t items_truncated = 0;
  std::uint64_t recycle_failed = 0;
  [[nodiscard]] std::uint64_t dropped() const noexcept {
    return dropped_queue_full + dropped_superseded + dropped_stale + dropped_no_slot;
  }
};
[[nodiscard]] QueueCounts read(const QueueCounters& c) noexcept;

// The pipeline's stages, in the order they run. queue_wait is submit -> take; end_to_end is
// the frame's stamp -> its detections submitted.
enum class Stage : std::uint8_t { queue_wait, preprocess, network, decode, end_to_end };
inline constexpr std::size_t kNumStages = 5;
[[nodiscard]] std::string_view name(Stage stage) noexcept;

struct RuntimeStats {
  QueueCounters frames;      // input: frames in, dropped by reason, points over capacity
  QueueCounters detections;  // output: detection sets out, dropped, detections over capacity
  Counter frames_processed;
  Counter frames_invalid;       // refused by the pipeline (e.g. every point rejected)
  Counter points_nan_inf;       // points with a NaN or infinite coordinate
  Counter points_out_of_range;  // finite points outside the configured range
  std::array<LatencyHistogram, kNumStages> latency{};

  [[nodiscard]] LatencyHistogram& stage(Stage s) noexcept {
    return latency[static_cast<std::size_t>(s)];
  }
};

struct Snapshot {
  QueueCounts frames;
  QueueCounts detections;
  std::uint64_t frames_processed = 0;
  std::uint64_t frames_invalid = 0;
  std::uint64_t points_nan_inf = 0;
  std::uint64_t points_out_of_range = 0;
  std::uint64_t points_over_capacity = 0;  // = frames.items_truncated
  std::array<LatencySummary, kNumStages> latency{};
};

// Safe from any thread at any time; allocates nothing.
[[nodiscard]] Snapshot snapshot(const RuntimeStats& stats) noexcept;

// A human-readable multi-line report. Allocates: call it off the hot path (a stats thread).
[[nodiscard]] std::string format(const Snapshot& s);

}  // namespace mixsup::runtime
