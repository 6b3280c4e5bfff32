#pragma once
// The runtime's two pools. Frames: a host thread (the DDS reader, a test, a bench) acquires a
// slot, copies up to max-points points into it (the rest are truncated and counted), stamps it
// and submits; the worker takes the newest, processes it and releases it. Detections go the
// other way: the worker acquires a detection slot, writes up to max-detections, submits; the
// host's writer thread takes, publishes and releases.
//
//   runtime::QueueCounters counters;   // usually RuntimeStats::frames
//   runtime::FramePool frames;
//   runtime::SlotRef<geometry::Point> slot;
//   if (frames.acquire(slot) == Status::ok) {
//     slot.append(points);  slot.header().id = seq;  slot.header().stamp_ns = stamp;
//     (void)frames.submit(slot, now_ns());
//   }
//   ... worker: if (frames.take(now_ns(), slot) == Status::ok) { work(slot.items());
//                                                           (void)frames.release(slot); }

#include "mixsup/geometry/point.hpp"
#include "mixsup/runtime/slot_pool.hpp"

namespace mixsup::runtime {

using FramePool = SlotPool<geometry::Point>;
using FrameSlot = SlotRef<geometry::Point>;

// Any fixed-size, trivially copyable detection record (e.g. models' detectors::Detection).
template <typename Detection>
using DetectionPool = SlotPool<Detection>;

// Frame slots: max_points each; a mailbox by default (one frame waiting, newer replaces older).
[[nodiscard]] constexpr SlotPoolConfig frame_pool_config(std::uint32_t max_points,
                                                         std::int64_t deadline_ns,
                                                         std::uint32_t queue_depth = 1) noexcept {
  return {queue_depth + 2, max_points, queue_depth, deadline_ns, true};
}

}  // namespace mixsup::runtime
