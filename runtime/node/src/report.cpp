// The node's status line and end-of-run report (host thread; these allocate).

#include "report.hpp"

#include <cstdio>
#include <string>

#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/node/node.hpp"

namespace mixsup::node {

namespace {

double ms(std::uint64_t ns) {
  return static_cast<double>(ns) * 1e-6;
}

double rate(std::uint64_t now, std::uint64_t before, double seconds) {
  return seconds > 0.0 ? static_cast<double>(now - before) / seconds : 0.0;
}

}  // namespace

std::uint64_t frames_dropped(const NodeCounts& c) noexcept {
  return c.pipeline.base.frames.dropped() + c.clouds_no_slot + c.clouds_stale_stamp +
         c.pipeline.frames_network_failed + c.publish_failed;
}

std::string drops_text(const NodeCounts& c) {
  std::string out;
  auto add = [&](const char* what, std::uint64_t n) {
    if (n == 0) {
      return;
    }
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s%s=%llu", out.empty() ? "" : " ", what,
                  static_cast<unsigned long long>(n));
    out += buf;
  };
  for (std::size_t i = 1; i < kCloudFaults; ++i) {
    if (c.rejected_by[i] != 0) {
      add(dds::to_string(static_cast<dds::CloudFault>(i)), c.rejected_by[i]);
    }
  }
  add("unknown_frame", c.clouds_unknown_frame);
  const runtime::QueueCounts& f = c.pipeline.base.frames;
  add("superseded", f.dropped_superseded);
  add("queue_full", f.dropped_queue_full);
  add("stale", f.dropped_stale);
  add("stale_stamp", c.clouds_stale_stamp);
  add("no_slot", f.dropped_no_slot + c.clouds_no_slot);
  add("network_failed", c.pipeline.frames_network_failed);
  add("publish_failed", c.publish_failed);
  return out.empty() ? "none" : out;
}

dds::Diagnostic diagnostic(const NodeCounts& now, const NodeCounts& before, double seconds,
                           const std::string& weights) {
  dds::Diagnostic d;
  d.name = "mixsup-node: detector";
  const std::size_t slash = weights.find_last_of('/');
  d.hardware_id = slash == std::string::npos ? weights : weights.substr(slash + 1);
  const std::uint64_t failed = (now.pipeline.frames_network_failed + now.publish_failed) -
                               (before.pipeline.frames_network_failed + before.publish_failed);
  const std::uint64_t refused = now.clouds_rejected - before.clouds_rejected;
  const std::uint64_t dropped = frames_dropped(now) - frames_dropped(before);
  const std::uint64_t taken = now.clouds_taken - before.clouds_taken;
  char buf[160];
  if (failed > 0) {
    d.level = dds::diagnostic_level::kError;
    std::snprintf(buf, sizeof buf, "%llu frames failed in the network or publish this period",
                  static_cast<unsigned long long>(failed));
  } else if (refused > 0 || dropped > 0) {
    d.level = dds::diagnostic_level::kWarn;
    std::snprintf(buf, sizeof buf, "%llu clouds refused, %llu dropped this period",
                  static_cast<unsigned long long>(refused),
                  static_cast<unsigned long long>(dropped));
  } else if (taken == 0) {
    d.level = dds::diagnostic_level::kWarn;
    std::snprintf(buf, sizeof buf, "no cloud this period");
  } else {
    d.level = dds::diagnostic_level::kOk;
    std::snprintf(buf, sizeof buf, "serving");
  }
  d.message = buf;
  auto add = [&d](const char* key, const std::string& value) { d.values.push_back({key, value}); };
  auto count = [](std::uint64_t v) { return std::to_string(v); };
  auto fixed = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return std::string(b);
  };
  add("frames_in", count(now.clouds_taken));
  add("frames_out", count(now.published));
  add("frames_dropped", count(frames_dropped(now)));
  add("clouds_refused", count(now.clouds_rejected));
  add("objects_published", count(now.objects_published));
  add("input_hz", fixed(rate(now.clouds_taken, before.clouds_taken, seconds)));
  add("output_hz", fixed(rate(now.published, before.published, seconds)));
  add("take_to_publish_p50_ms", fixed(ms(now.take_to_publish.p50_ns)));
  add("take_to_publish_p99_ms", fixed(ms(now.take_to_publish.p99_ns)));
  add("stamp_to_publish_p99_ms", fixed(ms(now.stamp_to_publish.p99_ns)));
  add("points_out_of_grid", count(now.points_out_of_grid));
  add("points_over_capacity", count(now.points_over_capacity));
  add("drops", drops_text(now));
  return d;
}

std::string Node::status_line(const NodeCounts& now, const NodeCounts& before, double seconds) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "mixsup-node: in %.1f Hz, out %.1f Hz, take->publish p50 %.2f ms p99 %.2f ms, "
                "frames %llu in / %llu out, refused %llu, drops: %s",
                rate(now.clouds_taken, before.clouds_taken, seconds),
                rate(now.published, before.published, seconds), ms(now.take_to_publish.p50_ns),
                ms(now.take_to_publish.p99_ns), static_cast<unsigned long long>(now.clouds_taken),
                static_cast<unsigned long long>(now.published),
                static_cast<unsigned long long>(now.clouds_rejected), drops_text(now).c_str());
  return buf;
}

std::string Node::report(const NodeCounts& c) {
  std::string out = "pipeline (the first 2 frames are the start-up warm-up):\n";
  out += runtime::format(c.pipeline);
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "node: %llu clouds taken, %llu refused, %llu without a slot, %llu non-finite points "
      "skipped; %llu DetectedObjects published (%llu objects), %llu failed\n"
      "node: points: %llu outside the model's grid (culled on copy), %llu in it beyond the "
      "frame slot's room\n"
      "node: intensity: %llu points clamped to [0, 1], %llu clouds without it (filled)\n"
      "node: take -> publish p50 %.2f ms, p90 %.2f ms, p99 %.2f ms, max %.2f ms (%llu sets)\n"
      "node: header.stamp -> publish p50 %.2f ms, p99 %.2f ms (%llu sets; the sender's clock)\n"
      "node: drops by reason: %s\n",
      static_cast<unsigned long long>(c.clouds_taken),
      static_cast<unsigned long long>(c.clouds_rejected),
      static_cast<unsigned long long>(c.clouds_no_slot),
      static_cast<unsigned long long>(c.points_non_finite),
      static_cast<unsigned long long>(c.published),
      static_cast<unsigned long long>(c.objects_published),
      static_cast<unsigned long long>(c.publish_failed),
      static_cast<unsigned long long>(c.points_out_of_grid),
      static_cast<unsigned long long>(c.points_over_capacity),
      static_cast<unsigned long long>(c.points_intensity_clamped),
      static_cast<unsigned long long>(c.clouds_intensity_filled), ms(c.take_to_publish.p50_ns),
      ms(c.take_to_publish.p90_ns), ms(c.take_to_publish.p99_ns), ms(c.take_to_publish.max_ns),
      static_cast<unsigned long long>(c.take_to_publish.count), ms(c.stamp_to_publish.p50_ns),
      ms(c.stamp_to_publish.p99_ns), static_cast<unsigned long long>(c.stamp_to_publish.count),
      drops_text(c).c_str());
  out += buf;
  // One machine-readable line for scripts and tests.
  std::snprintf(buf, sizeof buf,
                "node totals: taken=%llu refused=%llu dropped=%llu published=%llu\n",
                static_cast<unsigned long long>(c.clouds_taken),
                static_cast<unsigned long long>(c.clouds_rejected),
                static_cast<unsigned long long>(frames_dropped(c)),
                static_cast<unsigned long long>(c.published));
  out += buf;
  return out;
}

}  // namespace mixsup::node
