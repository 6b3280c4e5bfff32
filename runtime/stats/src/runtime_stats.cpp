#include "mixsup/runtime/runtime_stats.hpp"

#include <cstdarg>
#include <cstdio>

namespace mixsup::runtime {

QueueCounts read(const QueueCounters& c) noexcept {
  QueueCounts v;
  v.submitted = c.submitted.value();
  v.taken = c.taken.value();
  v.dropped_queue_full = c.dropped_queue_full.value();
  v.dropped_superseded = c.dropped_superseded.value();
  v.dropped_stale = c.dropped_stale.value();
  v.dropped_no_slot = c.dropped_no_slot.value();
  v.items_truncated = c.items_truncated.value();
  v.recycle_failed = c.recycle_failed.value();
  return v;
}

std::string_view name(Stage stage) noexcept {
  switch (stage) {
    case Stage::queue_wait:
      return "queue_wait";
    case Stage::preprocess:
      return "preprocess";
    case Stage::network:
      return "network";
    case Stage::decode:
      return "decode";
    case Stage::end_to_end:
      return "end_to_end";
  }
  return "unknown";
}

Snapshot snapshot(const RuntimeStats& stats) noexcept {
  Snapshot s;
  s.frames = read(stats.frames);
  s.detections = read(stats.detections);
  s.frames_processed = stats.frames_processed.value();
  s.frames_invalid = stats.frames_invalid.value();
  s.points_nan_inf = stats.points_nan_inf.value();
  s.points_out_of_range = stats.points_out_of_range.value();
  s.points_over_capacity = s.frames.items_truncated;
  for (std::size_t i = 0; i < kNumStages; ++i) {
    s.latency[i] = stats.latency[i].summarize();
  }
  return s;
}

namespace {

__attribute__((format(printf, 2, 3))) void append(std::string& out, const char* format, ...) {
  char line[256];
  std::va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(line, sizeof line, format, args);
  va_end(args);
  if (n > 0) {
    out.append(line, static_cast<std::size_t>(n) < sizeof line ? static_cast<std::size_t>(n)
                                                               : sizeof line - 1);
  }
}

void append_queue(std::string& out, const char* what, const QueueCounts& q) {
  append(out,
         "%-10s submitted %llu, taken %llu, dropped %llu (queue_full %llu, superseded %llu, "
         "stale %llu, no_slot %llu), truncated items %llu\n",
         what, static_cast<unsigned long long>(q.submitted),
         static_cast<unsigned long long>(q.taken), static_cast<unsigned long long>(q.dropped()),
         static_cast<unsigned long long>(q.dropped_queue_full),
         static_cast<unsigned long long>(q.dropped_superseded),
         static_cast<unsigned long long>(q.dropped_stale),
         static_cast<unsigned long long>(q.dropped_no_slot),
         static_cast<unsigned long long>(q.items_truncated));
  if (q.recycle_failed != 0) {
    append(out, "%-10s SLOTS LOST: %llu failed recycles (a broken pool)\n", what,
           static_cast<unsigned long long>(q.recycle_failed));
  }
}

double ms(std::uint64_t ns) {
  return static_cast<double>(ns) * 1e-6;
}

}  // namespace

std::string format(const Snapshot& s) {
  std::string out;
  append_queue(out, "frames", s.frames);
  append_queue(out, "detections", s.detections);
  append(out, "processed  %llu frames, invalid %llu\n",
         static_cast<unsigned long long>(s.frames_processed),
         static_cast<unsigned long long>(s.frames_invalid));
  append(out, "points rejected: nan/inf %llu, out of range %llu, over capacity %llu\n",
         static_cast<unsigned long long>(s.points_nan_inf),
         static_cast<unsigned long long>(s.points_out_of_range),
         static_cast<unsigned long long>(s.points_over_capacity));
  append(out, "%-12s %10s %10s %10s %10s %10s %10s\n", "stage (ms)", "count", "mean", "p50", "p90",
         "p99", "max");
  for (std::size_t i = 0; i < kNumStages; ++i) {
    const LatencySummary& l = s.latency[i];
    const std::string_view n = name(static_cast<Stage>(i));
    append(out, "%-12.*s %10llu %10.3f %10.3f %10.3f %10.3f %10.3f\n", static_cast<int>(n.size()),
           n.data(), static_cast<unsigned long long>(l.count), l.mean_ns * 1e-6, ms(l.p50_ns),
           ms(l.p90_ns), ms(l.p99_ns), ms(l.max_ns));
  }
  append(out, "(percentiles from log buckets: within +7.5 %% above the true value, never below)\n");
  return out;
}

}  // namespace mixsup::runtime
