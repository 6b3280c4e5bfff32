// mixsup replay: a data set's point clouds (synthetic or KITTI velodyne/*.bin) published as
// sensor_msgs/PointCloud2 on DDS at a fixed rate, as a LiDAR driver would. --manifest records
// which frame each stamp carried, so `mixsup listen` can name its result files after the frames.

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mixsup/dds/entities.hpp"
#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/velodyne.hpp"

#include "commands.hpp"
#include "dds_common.hpp"

namespace mixsup::cli {

namespace {

struct ReplayArgs {
  std::string data;
  std::string topic = "/sensing/lidar/pointcloud";
  std::string frame_id = "base_link";
  std::uint32_t domain = 0;
  double rate = 10.0;
  bool loop = false;
  std::size_t count = 0;
  double duration = 0.0;
  double wait_subscribers = 5.0;
  std::string manifest;
  std::size_t malformed_every = 0;
  bool quiet = false;
};

// Test aid (--malformed-every): spoils one header field of a valid cloud, a different way each
// time, so a node's refusal counters can be checked per reason.
const char* spoil(dds::PointCloud2Msg& msg, std::size_t k) {
  switch (k % 6) {
    case 0:
      msg.point_step = 0;
      return "point_step 0";
    case 1:
      msg.width += 10;  // row_step and data stay: rows claim more than they hold
      return "width past row_step";
    case 2:
      msg.fields._buffer[0].datatype = 8;  // x as FLOAT64
      return "x not float32";
    case 3:
      msg.fields._buffer[1].offset = 2;  // y overlaps x
      return "overlapping fields";
    case 4:
      msg.data._length /= 2;
      return "data shorter than row_step x height";
    default:
      msg.fields._length = 2;  // no z
      return "no z field";
  }
}

std::int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void run_replay(const ReplayArgs& a) {
  if (a.rate <= 0.0 || a.rate > 1000.0) {
    throw std::runtime_error("--rate must be in (0, 1000] Hz");
  }
  const std::vector<std::string> ids = kitti::list_frames(a.data);
  if (ids.empty()) {
    throw std::runtime_error(a.data + " holds no frames (velodyne/*.bin)");
  }
  // Read before the clock starts: the publisher keeps its rate whatever the disk does.
  std::vector<std::vector<geometry::Point>> clouds;
  clouds.reserve(ids.size());
  std::size_t max_points = 0;
  for (const std::string& id : ids) {
    clouds.push_back(
        kitti::read_velodyne(std::filesystem::path(a.data) / "velodyne" / (id + ".bin")));
    max_points = std::max(max_points, clouds.back().size());
  }
  std::ofstream manifest;
  if (!a.manifest.empty()) {
    manifest.open(a.manifest);
    if (!manifest) {
      throw std::runtime_error("cannot write " + a.manifest);
    }
  }

  DdsEndpoint ep =
      open_endpoint(a.domain, dds::TypeSupport<dds::PointCloud2Msg>::descriptor(), a.topic);
  dds::Writer writer;
  check(dds::Writer::create(ep.participant, ep.topic, {.reliable = false, .depth = 1}, writer),
        "PointCloud2 writer");
  dds::Sample<dds::PointCloud2Msg> sample;
  if (!dds::reserve_point_cloud(sample.get(), static_cast<std::uint32_t>(max_points))) {
    throw std::runtime_error("a frame of " + std::to_string(max_points) +
                             " points does not fit one PointCloud2");
  }
  dds::PointCloud2Msg& msg = sample.get();

  const std::string topic_name = dds::Topic::dds_topic_name(a.topic);
  if (a.wait_subscribers > 0.0) {
    std::fprintf(stderr, "replay: waiting up to %.0f s for a subscriber on %s\n",
                 a.wait_subscribers, topic_name.c_str());
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(a.wait_subscribers);
    while (writer.matched_readers() == 0 && std::chrono::steady_clock::now() < until &&
           !stop_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    // The writer has seen the reader; the reader may not have seen the writer yet, and a best-
    // effort reader drops samples from a writer it does not know: let discovery settle.
    if (writer.matched_readers() > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
  }
  std::fprintf(stderr, "replay: %zu frames from %s -> %s at %.1f Hz%s (%d subscriber(s))\n",
               ids.size(), a.data.c_str(), topic_name.c_str(), a.rate, a.loop ? ", looping" : "",
               writer.matched_readers());

  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / a.rate));
  const auto start = std::chrono::steady_clock::now();
  auto next = start;
  std::size_t sent = 0;
  std::size_t malformed = 0;
  std::size_t failed = 0;
  auto last_line = start;
  while (!stop_requested()) {
    if (a.count > 0 && sent >= a.count) {
      break;
    }
    if (!a.loop && sent >= clouds.size()) {
      break;
    }
    if (a.duration > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
            a.duration) {
      break;
    }
    std::this_thread::sleep_until(next);
    next += period;
    const std::size_t f = sent % clouds.size();
    const std::int64_t stamp = wall_ns();
    dds::fill_cloud(clouds[f], stamp, a.frame_id.c_str(), msg);
    const bool spoilt = a.malformed_every > 0 && (sent + 1) % a.malformed_every == 0;
    if (spoilt) {
      (void)spoil(msg, malformed);
      ++malformed;
    }
    if (!writer.write(&msg).ok()) {
      ++failed;
    }
    if (manifest.is_open()) {
      manifest << stamp << ' ' << ids[f] << (spoilt ? " malformed" : "") << '\n';
    }
    ++sent;
    const auto now = std::chrono::steady_clock::now();
    if (!a.quiet && now - last_line >= std::chrono::seconds(5)) {
      last_line = now;
      std::fprintf(stderr, "replay: %zu clouds published (%zu malformed)\n", sent, malformed);
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Deleting the writer right after the last write can cut that cloud's fragments off on the
  // way out (best effort: nothing resends them). Linger one period, at least 200 ms.
  std::this_thread::sleep_for(
      std::max(period, std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::milliseconds(200))));
  std::printf(
      "replay: published %zu clouds (%zu valid, %zu malformed, %zu write errors) in "
      "%.1f s, %.2f Hz\n",
      sent, sent - malformed, malformed, failed, seconds,
      seconds > 0.0 ? static_cast<double>(sent) / seconds : 0.0);
}

}  // namespace

void add_replay(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "replay", "Publish a data set's clouds as sensor_msgs/PointCloud2 on DDS at a rate");
  auto a = std::make_shared<ReplayArgs>();
  cmd->add_option("--data", a->data, "Data set folder (KITTI layout: velodyne/*.bin)")->required();
  cmd->add_option("--topic", a->topic, "ROS 2 topic (on the wire: rt/<topic>)")
      ->capture_default_str();
  cmd->add_option("--frame-id", a->frame_id, "header.frame_id of the clouds")
      ->capture_default_str();
  cmd->add_option("--domain", a->domain, "DDS domain id")->capture_default_str();
  cmd->add_option("--rate", a->rate, "Clouds per second")->capture_default_str();
  cmd->add_flag("--loop", a->loop, "Start over after the last frame");
  cmd->add_option("--count", a->count,
                  "Stop after this many clouds (0: one pass, or forever with --loop)");
  cmd->add_option("--duration", a->duration, "Stop after this many seconds (0: no limit)");
  cmd->add_option("--wait-subscribers", a->wait_subscribers,
                  "Seconds to wait for a subscriber before publishing (0: do not wait)")
      ->capture_default_str();
  cmd->add_option("--manifest", a->manifest,
                  "Write one line per cloud: stamp (ns) and frame id, for mixsup listen");
  cmd->add_option("--malformed-every", a->malformed_every,
                  "Test aid: spoil every K-th cloud's header (each time another way)");
  cmd->add_flag("--quiet", a->quiet, "No progress lines");
  cmd->callback([a] {
    install_stop_handlers();
    run_replay(*a);
  });
}

}  // namespace mixsup::cli
