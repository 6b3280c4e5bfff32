// mixsup listen: subscribes to autoware_perception_msgs/DetectedObjects, prints one line per
// message, and at the end writes KITTI result files (named after the frames when replay's
// --manifest is given) that `mixsup eval` scores against the data set.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "mixsup/dds/detections.hpp"
#include "mixsup/dds/diagnostics.hpp"
#include "mixsup/dds/entities.hpp"
#include "mixsup/dds/sample.hpp"
#include "mixsup/dds/time.hpp"
#include "mixsup/kitti/dataset.hpp"

#include "commands.hpp"
#include "dds_common.hpp"
#include "result_file.hpp"

namespace mixsup::cli {

namespace {

struct ListenArgs {
  std::string topic = "/perception/object_recognition/detection/objects";
  std::uint32_t domain = 0;
  double duration = 0.0;
  std::size_t count = 0;
  std::string out;
  std::string manifest;
  std::string data;
  std::uint32_t max_objects = 500;
  double wait_publishers = 0.0;
  bool quiet = false;
  bool status = false;       // the node's NodeStatus topic instead of DetectedObjects
  bool diagnostics = false;  // /diagnostics (DiagnosticArray) instead of DetectedObjects
};

struct Received {
  std::int64_t stamp_ns = 0;
  std::vector<detectors::Detection> detections;
};

const char* class_name(std::int32_t cls) {
  switch (cls) {
    case 0:
      return "Car";
    case 1:
      return "Pedestrian";
    case 2:
      return "Cyclist";
    default:
      return "Unknown";
  }
}

// stamp (ns) -> frame id, from replay --manifest (malformed clouds have no detections).
std::map<std::int64_t, std::string> read_manifest(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot read the manifest " + path);
  }
  std::map<std::int64_t, std::string> m;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    long long stamp = 0;
    char id[64] = {};
    if (std::sscanf(line.c_str(), "%lld %63s", &stamp, id) != 2) {
      throw std::runtime_error(path + ":" + std::to_string(n) + ": expected 'stamp frame_id'");
    }
    m[static_cast<std::int64_t>(stamp)] = id;
  }
  return m;
}

void write_results(const ListenArgs& a, const std::vector<Received>& got) {
  std::map<std::int64_t, std::string> names;
  if (!a.manifest.empty()) {
    names = read_manifest(a.manifest);
  }
  std::filesystem::create_directories(a.out);
  std::size_t written = 0;
  std::size_t unnamed = 0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    std::string id;
    if (a.manifest.empty()) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%06zu", i);
      id = buf;
    } else if (const auto it = names.find(got[i].stamp_ns); it != names.end()) {
      id = it->second;
    } else {
      ++unnamed;
      continue;
    }
    io::Frame frame;
    if (!a.data.empty()) {
      frame = kitti::read_frame(a.data, id);
    }
    write_result_file(std::filesystem::path(a.out) / (id + ".txt"), frame, got[i].detections);
    ++written;
  }
  std::printf("listen: wrote %zu result files to %s", written, a.out.c_str());
  if (unnamed > 0) {
    std::printf(" (%zu messages with a stamp not in the manifest skipped)", unnamed);
  }
  std::printf("\n");
}

// Until the time is up or a publisher matched; then says how many matched (the tests wait on
// that line).
void wait_for_publishers(const dds::Reader& reader, double seconds) {
  if (seconds <= 0.0) {
    return;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (reader.matched_writers() == 0 && std::chrono::steady_clock::now() < until &&
         !stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::fprintf(stderr, "listen: %d publisher(s) matched\n", reader.matched_writers());
}

[[nodiscard]] bool time_is_up(const ListenArgs& a, std::chrono::steady_clock::time_point start) {
  return a.duration > 0.0 &&
         std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
             a.duration;
}

void print_status(const char* prefix, const dds::NodeStatusMsg& s) {
  std::printf(
      "%sframes_in %llu frames_out %llu frames_dropped %llu clouds_rejected %llu input_hz %.1f "
      "output_hz %.1f latency_p50_ms %.1f latency_p99_ms %.1f drops \"%s\"\n",
      prefix, static_cast<unsigned long long>(s.frames_in),
      static_cast<unsigned long long>(s.frames_out),
      static_cast<unsigned long long>(s.frames_dropped),
      static_cast<unsigned long long>(s.clouds_rejected), static_cast<double>(s.input_hz),
      static_cast<double>(s.output_hz), static_cast<double>(s.latency_p50_ms),
      static_cast<double>(s.latency_p99_ms), s.drops != nullptr ? s.drops : "");
  std::fflush(stdout);
}

void print_diagnostics(const char* prefix, const dds::DiagnosticArrayMsg& msg) {
  for (const dds::Diagnostic& d : dds::read_diagnostic_array(msg)) {
    std::printf("%s%s \"%s\" hardware_id \"%s\": %s;", prefix, dds::level_name(d.level).c_str(),
                d.name.c_str(), d.hardware_id.c_str(), d.message.c_str());
    for (const dds::KeyValue& kv : d.values) {
      std::printf(" %s=%s", kv.key.c_str(), kv.value.c_str());
    }
    std::printf("\n");
  }
  std::fflush(stdout);
}

// A health topic of the node (its status, or /diagnostics): one line per sample, and the last
// one again at the end (scripts read that line).
template <class Msg, class Print>
void run_listen_health(const ListenArgs& a, const char* what, const char* type_name, Print print) {
  if (!a.out.empty() || !a.manifest.empty() || !a.data.empty()) {
    throw std::runtime_error(std::string(what) +
                             " prints the node's health: --out, --manifest and --data "
                             "are for detections");
  }
  DdsEndpoint ep = open_endpoint(a.domain, dds::TypeSupport<Msg>::descriptor(), a.topic);
  dds::Reader reader;
  // Best effort matches both the status writer (best effort) and the diagnostics one
  // (reliable); depth 8 keeps a burst.
  const std::string reader_name = std::string(type_name) + " reader";
  check(dds::Reader::create(ep.participant, ep.topic, {.reliable = false, .depth = 8}, reader),
        reader_name.c_str());
  dds::Sample<Msg> sample;
  std::fprintf(stderr, "listen: subscribed to %s on domain %u\n",
               dds::Topic::dds_topic_name(a.topic).c_str(), a.domain);
  wait_for_publishers(reader, a.wait_publishers);
  std::size_t got = 0;
  const auto start = std::chrono::steady_clock::now();
  dds_sample_info_t info{};
  while (!stop_requested() && (a.count == 0 || got < a.count) && !time_is_up(a, start)) {
    if (!reader.wait(100'000'000)) {
      continue;
    }
    while (reader.take_one(sample.ptr(), info) > 0) {
      if (!info.valid_data) {
        continue;
      }
      ++got;
      if (!a.quiet) {
        print(std::string("listen: ") + what + " ", sample.get());
      }
    }
  }
  std::printf("listen: received %zu %s\n", got, type_name);
  if (got > 0) {
    print(std::string("listen: last ") + what + " ", sample.get());
  }
}

void run_listen(const ListenArgs& a) {
  if (a.status) {
    run_listen_health<dds::NodeStatusMsg>(
        a, "status", "NodeStatus", [](const std::string& prefix, const dds::NodeStatusMsg& m) {
          print_status(prefix.c_str(), m);
        });
    return;
  }
  if (a.diagnostics) {
    run_listen_health<dds::DiagnosticArrayMsg>(
        a, "diagnostics", "DiagnosticArray",
        [](const std::string& prefix, const dds::DiagnosticArrayMsg& m) {
          print_diagnostics(prefix.c_str(), m);
        });
    return;
  }
  if (!a.manifest.empty() && a.out.empty()) {
    throw std::runtime_error("--manifest names result files: give --out DIR as well");
  }
  DdsEndpoint ep =
      open_endpoint(a.domain, dds::TypeSupport<dds::DetectedObjectsMsg>::descriptor(), a.topic);
  dds::Reader reader;
  // Reliable keep-last 8: the listener should not lose a set to its own printing.
  check(dds::Reader::create(ep.participant, ep.topic, {.reliable = true, .depth = 8}, reader),
        "DetectedObjects reader");
  dds::Sample<dds::DetectedObjectsMsg> sample;
  dds::reserve_detected_objects(sample.get(), a.max_objects);
  std::vector<detectors::Detection> dets(a.max_objects);
  std::fprintf(stderr, "listen: subscribed to %s on domain %u\n",
               dds::Topic::dds_topic_name(a.topic).c_str(), a.domain);
  wait_for_publishers(reader, a.wait_publishers);

  std::vector<Received> got;
  std::size_t objects = 0;
  const auto start = std::chrono::steady_clock::now();
  dds_sample_info_t info{};
  while (!stop_requested() && (a.count == 0 || got.size() < a.count) && !time_is_up(a, start)) {
    if (!reader.wait(100'000'000)) {
      continue;
    }
    while (reader.take_one(sample.ptr(), info) > 0) {
      if (!info.valid_data) {
        continue;
      }
      const dds::DetectedObjectsMsg& msg = sample.get();
      const std::size_t n = dds::read_detected_objects(msg, dets);
      Received r;
      r.stamp_ns = dds::to_ns(msg.header.stamp);
      r.detections.assign(dets.begin(), dets.begin() + static_cast<std::ptrdiff_t>(n));
      objects += n;
      if (!a.quiet) {
        std::printf("listen: #%zu stamp %.3f s: %zu objects", got.size(),
                    static_cast<double>(r.stamp_ns) * 1e-9, n);
        for (std::size_t k = 0; k < n && k < 3; ++k) {
          const geometry::Box& b = r.detections[k].box;
          std::printf("%s %s %.2f at (%.1f, %.1f, %.1f)", k == 0 ? ":" : ",",
                      class_name(r.detections[k].cls), static_cast<double>(r.detections[k].score),
                      static_cast<double>(b.x), static_cast<double>(b.y), static_cast<double>(b.z));
        }
        std::printf("%s\n", n > 3 ? ", ..." : "");
        std::fflush(stdout);
      }
      got.push_back(std::move(r));
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("listen: received %zu DetectedObjects (%zu objects) in %.1f s\n", got.size(), objects,
              seconds);
  if (!a.out.empty()) {
    write_results(a, got);
  }
}

}  // namespace

void add_listen(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "listen", "Subscribe to DetectedObjects on DDS; print them and write KITTI result files");
  auto a = std::make_shared<ListenArgs>();
  auto* topic = cmd->add_option("--topic", a->topic, "ROS 2 topic (on the wire: rt/<topic>)")
                    ->capture_default_str();
  cmd->add_option("--domain", a->domain, "DDS domain id")->capture_default_str();
  cmd->add_option("--duration", a->duration, "Stop after this many seconds (0: at a signal)");
  cmd->add_option("--count", a->count, "Stop after this many messages (0: no limit)");
  cmd->add_option("--out", a->out, "At the end, write KITTI result files into this folder");
  cmd->add_option("--manifest", a->manifest,
                  "replay's --manifest: name the result files after the frames");
  cmd->add_option("--data", a->data,
                  "The replayed data set (its calib makes the result files camera-complete)");
  cmd->add_option("--max-objects", a->max_objects, "Objects kept per message")
      ->capture_default_str();
  cmd->add_option("--wait-publishers", a->wait_publishers,
                  "Seconds to wait for a publisher before listening (then says how many matched)");
  cmd->add_flag("--quiet", a->quiet, "No line per message");
  cmd->add_flag("--status", a->status,
                "Read mixsup-node's status (mixsup_msgs/NodeStatus, topic /mixsup/status unless "
                "--topic) instead of detections");
  cmd->add_flag("--diagnostics", a->diagnostics,
                "Read diagnostic_msgs/DiagnosticArray (topic /diagnostics unless --topic) "
                "instead of detections")
      ->excludes("--status");
  cmd->callback([a, topic] {
    if (a->status && topic->count() == 0) {
      a->topic = "/mixsup/status";
    }
    if (a->diagnostics && topic->count() == 0) {
      a->topic = "/diagnostics";
    }
    install_stop_handlers();
    run_listen(*a);
  });
}

}  // namespace mixsup::cli
