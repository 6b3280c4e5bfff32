// mixsup replay: a data set's point clouds (synthetic or KITTI velodyne/*.bin) published as
// sensor_msgs/PointCloud2 on DDS at a fixed rate, as a LiDAR driver would. --manifest records
// which frame each stamp carried, so `mixsup listen` can name its result files after the frames.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "mixsup/dds/entities.hpp"
#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"
#include "mixsup/dds/time.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/kitti/velodyne.hpp"

#include "commands.hpp"
#include "dds_common.hpp"

namespace mixsup::cli {

namespace {

struct ReplayArgs {
  std::string data;
  std::string topic = "/sensing/lidar/pointcloud";
  std::string frame_id = "velodyne";
  float translate_z = 0.0F;
  std::uint32_t domain = 0;
  double rate = 10.0;
  bool loop = false;
  std::size_t count = 0;
  double duration = 0.0;
  double wait_subscribers = 5.0;
  std::string manifest;
  std::size_t malformed_every = 0;
  std::int64_t stamp_age_ms = 0;
  std::string layout = "float";
  bool quiet = false;
};

// --layout: the point layouts LiDAR drivers publish (io/dds/README.md, "Intensity"), so that a
// node can be tested on them. Every layout but `float` carries the reflectance as an 8-bit code
// k = round(255 i): `float8` is mixsup's float layout with reflectance k / 255, the reference
// the others convert back to with the node's documented options.
struct LayoutField {
  const char* name;
  std::uint32_t offset;
  std::uint8_t datatype;
};
struct DriverLayout {
  const char* name;
  std::uint32_t point_step;
  std::vector<LayoutField> fields;
};

const std::vector<DriverLayout>& driver_layouts() {
  using namespace dds::point_field;
  static const std::vector<DriverLayout> layouts = {
      {"float8",
       16,
       {{"x", 0, kFloat32}, {"y", 4, kFloat32}, {"z", 8, kFloat32}, {"intensity", 12, kFloat32}}},
      {"autoware",
       16,
       {{"x", 0, kFloat32},
        {"y", 4, kFloat32},
        {"z", 8, kFloat32},
        {"intensity", 12, kUint8},
        {"return_type", 13, kUint8},
        {"channel", 14, kUint16}}},
      {"autoware-aedt",
       32,
       {{"x", 0, kFloat32},
        {"y", 4, kFloat32},
        {"z", 8, kFloat32},
        {"intensity", 12, kUint8},
        {"return_type", 13, kUint8},
        {"channel", 14, kUint16},
        {"azimuth", 16, kFloat32},
        {"elevation", 20, kFloat32},
        {"distance", 24, kFloat32},
        {"time_stamp", 28, kUint32}}},
      {"velodyne",
       32,
       {{"x", 0, kFloat32},
        {"y", 4, kFloat32},
        {"z", 8, kFloat32},
        {"intensity", 16, kFloat32},
        {"ring", 20, kUint16},
        {"time", 24, kFloat32}}},
      {"ouster",
       48,
       {{"x", 0, kFloat32},
        {"y", 4, kFloat32},
        {"z", 8, kFloat32},
        {"intensity", 16, kFloat32},
        {"t", 20, kUint32},
        {"reflectivity", 24, kUint16},
        {"ring", 26, kUint16},
        {"ambient", 28, kUint16},
        {"range", 32, kUint32}}},
      {"pcl",
       32,
       {{"x", 0, kFloat32}, {"y", 4, kFloat32}, {"z", 8, kFloat32}, {"intensity", 16, kFloat32}}},
  };
  return layouts;
}

template <class T>
void put(std::uint8_t* p, T value) {
  std::memcpy(p, &value, sizeof(T));
}

// The cloud in `layout` (this host's byte order, one row). Allocates: the replay tool's own.
void fill_layout(const DriverLayout& layout, const std::vector<geometry::Point>& points,
                 std::int64_t stamp, const char* frame_id, dds::PointCloud2Msg& msg) {
  dds::from_ns(stamp, msg.header.stamp);
  (void)dds::copy_string(msg.header.frame_id, dds::kFrameIdCapacity, frame_id);
  const auto n_fields = static_cast<std::uint32_t>(layout.fields.size());
  dds::reserve(msg.fields, n_fields);
  for (std::uint32_t i = 0; i < n_fields; ++i) {
    dds_free(msg.fields._buffer[i].name);
    msg.fields._buffer[i].name = dds_string_dup(layout.fields[i].name);
    msg.fields._buffer[i].offset = layout.fields[i].offset;
    msg.fields._buffer[i].datatype = layout.fields[i].datatype;
    msg.fields._buffer[i].count = 1;
  }
  msg.fields._length = n_fields;
  const auto n = static_cast<std::uint32_t>(points.size());
  const std::uint32_t bytes = n * layout.point_step;
  dds::reserve(msg.data, bytes);
  msg.data._length = bytes;
  std::memset(msg.data._buffer, 0, bytes);
  const std::string_view name = layout.name;
  for (std::uint32_t i = 0; i < n; ++i) {
    const geometry::Point& q = points[i];
    std::uint8_t* p = msg.data._buffer + std::size_t{i} * layout.point_step;
    put(p + 0, q.x);
    put(p + 4, q.y);
    put(p + 8, q.z);
    const long code = std::lround(std::clamp(q.intensity, 0.0F, 1.0F) * 255.0F);
    const auto k = static_cast<std::uint8_t>(code);
    const float reflectance = static_cast<float>(k) * (1.0F / 255.0F);
    if (name == "float8") {
      put(p + 12, reflectance);
    } else if (name == "autoware" || name == "autoware-aedt") {
      put(p + 12, k);
      put(p + 13, std::uint8_t{1});
      put(p + 14, static_cast<std::uint16_t>(i % 128));
      if (name == "autoware-aedt") {
        put(p + 16, std::atan2(q.y, q.x));
        put(p + 20, 0.0F);
        put(p + 24, std::hypot(q.x, q.y, q.z));
        put(p + 28, i);
      }
    } else if (name == "velodyne") {
      put(p + 16, static_cast<float>(k));  // the driver's float 0..255
      put(p + 20, static_cast<std::uint16_t>(i % 64));
      put(p + 24, 1e-6F * static_cast<float>(i));
    } else if (name == "ouster") {
      put(p + 16, 40.0F * static_cast<float>(k));  // signal photons
      put(p + 20, i);
      put(p + 24, static_cast<std::uint16_t>(k * 257U));  // 255 -> 65535
      put(p + 26, static_cast<std::uint16_t>(i % 128));
      put(p + 28, std::uint16_t{300});
      put(p + 32, static_cast<std::uint32_t>(1000.0F * std::hypot(q.x, q.y, q.z)));
    } else {  // pcl
      put(p + 16, reflectance);
    }
  }
  msg.height = 1;
  msg.width = n;
  msg.is_bigendian = std::endian::native == std::endian::big;
  msg.point_step = layout.point_step;
  msg.row_step = bytes;
  msg.is_dense = true;
}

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
    if (a.translate_z != 0.0F) {
      for (geometry::Point& p : clouds.back()) {
        p.z += a.translate_z;
      }
    }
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
  const DriverLayout* layout = nullptr;
  if (a.layout != "float") {
    for (const DriverLayout& l : driver_layouts()) {
      if (a.layout == l.name) {
        layout = &l;
      }
    }
    if (layout == nullptr) {
      throw std::runtime_error("--layout " + a.layout + ": unknown layout");
    }
  }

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
    const std::int64_t stamp = wall_ns() - a.stamp_age_ms * 1'000'000;
    if (layout == nullptr) {
      dds::fill_cloud(clouds[f], stamp, a.frame_id.c_str(), msg);
    } else {
      fill_layout(*layout, clouds[f], stamp, a.frame_id.c_str(), msg);
    }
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
  cmd->add_option("--translate-z", a->translate_z,
                  "Add this to every point's z (metres): e.g. 1.73 puts a KITTI-frame cloud in a "
                  "vehicle frame with the ground at z = 0 (publish it with --frame-id base_link)")
      ->capture_default_str();
  cmd->add_option("--frame-id", a->frame_id,
                  "header.frame_id of the clouds (velodyne: KITTI's sensor frame, in which the "
                  "data sets are)")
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
  cmd->add_option("--layout", a->layout,
                  "Point layout: float (x y z intensity FLOAT32), or a driver's with the "
                  "reflectance as an 8-bit code: float8, autoware (PointXYZIRC), autoware-aedt "
                  "(PointXYZIRCAEDT), velodyne (intensity FLOAT32 0..255), ouster "
                  "(reflectivity UINT16), pcl (PointXYZI)")
      ->check(CLI::IsMember(
          {"float", "float8", "autoware", "autoware-aedt", "velodyne", "ouster", "pcl"}))
      ->capture_default_str();
  cmd->add_option("--stamp-age-ms", a->stamp_age_ms,
                  "Stamp each cloud this many ms before it is sent (a late sensor, to test a "
                  "subscriber's deadline)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{86'400'000}))
      ->capture_default_str();
  cmd->add_flag("--quiet", a->quiet, "No progress lines");
  cmd->callback([a] {
    install_stop_handlers();
    run_replay(*a);
  });
}

}  // namespace mixsup::cli
