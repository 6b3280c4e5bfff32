// mixsup-node: frozen weights on LiDAR streamed over DDS; detections back out on DDS, ROS 2 /
// Autoware wire-compatible. Options come from flags or a TOML/INI file (--config); a flag
// overrides the file. SIGINT / SIGTERM stop it cleanly and print the latency table.

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>

#include "mixsup/node/node.hpp"

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int /*signal*/) {
  g_stop.store(true);
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "mixsup-node: runs frozen mixsup weights on sensor_msgs/PointCloud2 from DDS and publishes "
      "autoware_perception_msgs/DetectedObjects (ROS 2 naming, loopback or network)");
  mixsup::node::NodeOptions o;
  double duration = 0.0;
  app.set_config("--config", "", "Options file (TOML or INI: one 'name = value' per option)");
  app.add_option("--weights", o.weights, "Frozen weights file (mixsup train / export)")->required();
  app.add_option("--input-topic", o.input_topic, "ROS 2 topic of the clouds")
      ->capture_default_str();
  app.add_option("--output-topic", o.output_topic, "ROS 2 topic of the detections")
      ->capture_default_str();
  app.add_option("--diagnostics-topic", o.diagnostics_topic,
                 "ROS 2 topic of diagnostic_msgs/DiagnosticArray, one per status period (empty: "
                 "none)")
      ->capture_default_str();
  app.add_option("--status-topic", o.status_topic, "ROS 2 topic of the node's status")
      ->capture_default_str();
  app.add_option("--frame-id", o.frame_id,
                 "The vehicle frame: the published objects' frame_id, and a frame clouds may "
                 "come in (ground at z = 0)")
      ->capture_default_str();
  app.add_option("--domain", o.domain, "DDS domain id")->capture_default_str();
  app.add_option("--max-points", o.max_points,
                 "Points per frame into the network (0: the model's capacity); more are "
                 "truncated and counted");
  app.add_option("--max-arena-bytes", o.max_arena_bytes,
                 "Refuse, before allocating, weights whose memory plan needs a larger arena "
                 "(0: no limit)")
      ->capture_default_str();
  app.add_option("--max-cloud-points", o.max_cloud_points, "Clouds with more points are refused")
      ->capture_default_str();
  app.add_option("--max-cloud-bytes", o.max_cloud_bytes,
                 "Size of the pre-allocated input sample (larger clouds still arrive, Cyclone "
                 "then grows the buffer once)")
      ->capture_default_str();
  app.add_option("--sensor-mount", o.sensor_mounts,
                 "A frame clouds may come in: \"FRAME X Y Z ROLL PITCH YAW\", the sensor "
                 "frame's pose in the vehicle frame (--frame-id) in metres and radians (ROS: "
                 "R = Rz(yaw) Ry(pitch) Rx(roll)); repeat for more sensors. Clouds in another "
                 "frame than these and --frame-id are refused and counted")
      ->capture_default_str();
  app.add_option("--output-frame", o.output_frame,
                 "frame_id of the published objects: empty for the vehicle frame (--frame-id), "
                 "or a --sensor-mount frame, the boxes moved into it (velodyne: the frame of "
                 "KITTI labels)");
  app.add_option("--deadline-ms", o.deadline_ms,
                 "Clouds whose header.stamp is older than this when taken (system clock), and "
                 "frames older than this since their take when the worker takes them, are "
                 "dropped and counted (0: none; at most 3600000)")
      ->check(CLI::Range(std::int64_t{0}, mixsup::node::kMaxDeadlineMs));
  app.add_option("--intensity-scale", o.intensity_scale,
                 "Raw intensity x this = the model's reflectance in [0, 1], then clamped (0: the "
                 "datatype's default: UINT8 1/255, UINT16 1/65535, float 1; Velodyne: 1/255)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--intensity-field", o.intensity_field,
                 "Intensity field name (empty: intensity, else i, else reflectivity; Ouster: "
                 "reflectivity)");
  std::string missing = "fill";
  app.add_option("--intensity-missing", missing,
                 "A cloud without the intensity field: fill (served, every intensity = "
                 "--intensity-fill) or refuse (counted as missing_intensity)")
      ->check(CLI::IsMember({"fill", "refuse"}))
      ->capture_default_str();
  app.add_option("--intensity-fill", o.intensity_fill,
                 "Intensity of every point of a cloud without the field, in [0, 1]")
      ->check(CLI::Range(0.0F, 1.0F))
      ->capture_default_str();
  app.add_option("--min-score", o.min_score, "Objects scoring below this are not published")
      ->check(CLI::Range(0.0F, 1.0F))
      ->capture_default_str();
  app.add_option("--duplicate-distance", o.duplicate_distance,
                 "An object of another class than a better one whose BEV centre lies within "
                 "this many metres of it is a duplicate, dropped (0: off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--duplicate-iou", o.duplicate_iou,
                 "... or whose BEV IoU with it is above this (1: off)")
      ->check(CLI::Range(0.0F, 1.0F))
      ->capture_default_str();
  app.add_option("--max-objects", o.max_objects,
                 "Objects per message at most, the best kept (0: the model's post_max); a cut "
                 "is counted")
      ->capture_default_str();
  app.add_option("--worker-cpu", o.worker_cpu, "Pin the worker thread to this core (-1: no)");
  app.add_option("--reader-cpu", o.reader_cpu, "Pin the DDS reader thread to this core");
  app.add_option("--writer-cpu", o.writer_cpu, "Pin the DDS writer thread to this core");
  app.add_flag("--realtime", o.realtime,
               "SCHED_FIFO for the reader (priority + 1), worker (priority) and writer "
               "(priority - 1), set as each starts (needs CAP_SYS_NICE)");
  app.add_option("--priority", o.priority, "The worker's SCHED_FIFO priority with --realtime")
      ->capture_default_str();
  app.add_flag("--mlock", o.lock_memory,
               "mlockall after start-up, the weights read into memory (failure is reported)");
  app.add_flag("--weights-mmap", o.weights_mmap,
               "Map the weights file instead of reading it into memory (then the file must not "
               "be rewritten in place while the node runs); ignored with --mlock");
  app.add_option("--status-period", o.status_period_s, "Seconds between status lines")
      ->capture_default_str();
  app.add_flag("--quiet", o.quiet, "No status line (the status topic is still published)");
  app.add_option("--duration", duration, "Stop after this many seconds (0: run until a signal)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  o.refuse_missing_intensity = missing == "refuse";
  install_signal_handlers();
  try {
    std::unique_ptr<mixsup::node::Node> node;
    if (const std::string error = mixsup::node::Node::create(o, node); !error.empty()) {
      std::fprintf(stderr, "mixsup-node: %s\n", error.c_str());
      return 1;
    }
    std::printf("mixsup-node: serving %s -> %s on domain %u (weights %s, arena %zu bytes)\n",
                o.input_topic.c_str(), o.output_topic.c_str(), o.domain, o.weights.c_str(),
                node->pipeline().arena().size());
    std::fflush(stdout);
    const int rc = node->run(g_stop, duration);
    std::printf("mixsup-node: stopped\n%s", mixsup::node::Node::report(node->counts()).c_str());
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mixsup-node: %s\n", e.what());
    return 1;
  }
}
