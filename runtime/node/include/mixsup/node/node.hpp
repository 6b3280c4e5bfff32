#pragma once
// mixsup-node: the runtime pipeline as a DDS node that ROS 2 / Autoware systems talk to
// unchanged. Three threads of its own besides the pipeline's worker:
//
//   reader  DDS PointCloud2 (best effort, keep last 1) -> take into one pre-sized sample ->
//           check the layout (bad clouds counted by reason, dropped) -> points into a frame slot
//   worker  the pipeline (runtime/pipeline): pillarise, network, decode, NMS
//   writer  detection slots -> one pre-sized DetectedObjects sample -> DDS (reliable, keep last 1)
//   host    (the caller of run()) a status line and the status topic every period
//
// Every DDS call stays on the reader, writer and host threads: Cyclone allocates and locks
// inside take and write (docs/design.md, "One frame, from DDS to detections"), the worker sees only
// the pools and the arena.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/node/frames.hpp"
#include "mixsup/runtime/counter.hpp"
#include "mixsup/runtime/latency_histogram.hpp"
#include "mixsup/runtime/pipeline.hpp"

namespace mixsup::node {

struct NodeOptions {
  std::string weights;
  // ROS 2 topic names; on the wire they become rt/<name> (io/dds).
  std::string input_topic = "/sensing/lidar/pointcloud";
  std::string output_topic = "/perception/object_recognition/detection/objects";
  std::string status_topic = "/mixsup/status";
  std::string diagnostics_topic = "/diagnostics";  // DiagnosticArray each period; empty: off
  // The vehicle frame: the published objects' frame, and a frame clouds may come in (ground
  // at z = 0). Clouds in a sensor frame need that sensor's mount (runtime/node/README.md,
  // "Frames"): "FRAME X Y Z ROLL PITCH YAW", the sensor frame's pose in the vehicle frame.
  std::string frame_id = "base_link";
  std::vector<std::string> sensor_mounts = {"velodyne 0 0 1.73 0 0 0"};
  // The published objects' frame: empty for the vehicle frame, or a mount's frame (boxes
  // moved into it; e.g. "velodyne" to compare with KITTI labels, which are in that frame).
  std::string output_frame;
  std::uint32_t domain = 0;
  std::int32_t max_points = 0;  // per frame into the network; 0: the model's capacity
  std::uint64_t max_cloud_points = 1'000'000;  // clouds with more points are refused
  std::uint32_t max_cloud_bytes = 32u << 20;   // the reader's pre-sized sample
  // > 0: a cloud whose header.stamp is older than this when the reader takes it (system
  // clock; a stamp <= 0 counts as unstamped), or a frame older than this since that take when
  // the worker takes it, is dropped and counted. At most kMaxDeadlineMs.
  std::int64_t deadline_ms = 0;
  // Intensity -> the model's reflectance in [0, 1] (io/dds/README.md, "Intensity"): scale 0 is
  // the datatype's default (UINT8 / 255, UINT16 / 65535, float as is); field empty: intensity,
  // else i, else reflectivity; a cloud without it is refused (refuse_missing_intensity) or
  // served with every intensity = intensity_fill.
  float intensity_scale = 0.0F;
  std::string intensity_field;
  bool refuse_missing_intensity = false;
  float intensity_fill = 0.0F;
  // The objects published (runtime/node/README.md, "Clean outputs"): below min_score dropped;
  // an object of another class than a better one whose BEV centre lies within
  // duplicate_distance metres or whose BEV IoU with it exceeds duplicate_iou dropped; at most
  // max_objects per message (0: the model's post_max); every drop counted by reason.
  float min_score = 0.3F;
  float duplicate_distance = 0.5F;
  float duplicate_iou = 0.5F;
  std::uint32_t max_objects = 0;
  int worker_cpu = -1;  // >= 0: pin the thread to that core
  int reader_cpu = -1;
  int writer_cpu = -1;
  // SCHED_FIFO, set as each thread starts, before its loop: the reader at priority + 1, the
  // worker at priority, the writer at priority - 1 (a new cloud pre-empts the publishing of the
  // last one). priority - 1 and priority + 1 must be valid SCHED_FIFO priorities.
  bool realtime = false;
  int priority = 10;
  bool lock_memory = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) after start-up
  // The weights are read into the node's memory (locked too with lock_memory), so a weights
  // file rewritten in place while the node runs changes nothing. weights_mmap maps the file
  // instead (shared page cache, faster start): then rewriting it in place changes the model
  // under the node and truncating it kills it (SIGBUS); ignored with lock_memory.
  bool weights_mmap = false;
  std::size_t max_arena_bytes = 0;  // > 0: weights whose plan needs a larger arena are refused
  double status_period_s = 1.0;
  bool quiet = false;  // no status line (the status topic is still published)
};

inline constexpr std::int64_t kMaxDeadlineMs = 3'600'000;  // an hour: no overflow in ns

// Why a cloud was refused; the first entries mirror dds::CloudFault.
inline constexpr std::size_t kCloudFaults = 16;

struct NodeCounts {
  runtime::PipelineCounts pipeline;
  std::uint64_t clouds_taken = 0;     // valid samples taken from DDS
  std::uint64_t clouds_rejected = 0;  // refused by the layout check (sum of rejected_by)
  std::array<std::uint64_t, kCloudFaults> rejected_by{};
  std::uint64_t clouds_no_slot = 0;            // no free frame slot (counted by the pool as well)
  std::uint64_t clouds_stale_stamp = 0;        // header.stamp older than the deadline at take
  std::uint64_t clouds_unknown_frame = 0;      // header.frame_id with no mount (in refused)
  std::uint64_t points_non_finite = 0;         // skipped by the reader
  std::uint64_t points_out_of_grid = 0;        // finite, outside the model's grid: culled on copy
  std::uint64_t points_over_capacity = 0;      // in the grid, beyond the frame slot's room
  std::uint64_t points_intensity_clamped = 0;  // converted intensity outside [0, 1], clamped
  std::uint64_t clouds_intensity_filled = 0;   // served without an intensity field (the fill)
  std::uint64_t published = 0;                 // DetectedObjects written
  std::uint64_t publish_failed = 0;            // dds_write returned an error
  std::uint64_t objects_published = 0;
  runtime::LatencySummary take_to_publish{};   // DDS take -> dds_write returned
  runtime::LatencySummary stamp_to_publish{};  // header.stamp -> written (system clock)
};

class Node {
 public:
  // Loads the weights, builds the pipeline, creates the DDS entities. Allocates; on failure
  // returns a message for a person (and `out` stays empty).
  [[nodiscard]] static std::string create(const NodeOptions& options, std::unique_ptr<Node>& out);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Starts the threads, serves until `stop` becomes true (or `duration_s` > 0 passes), stops
  // them and returns 0, or 1 with a message on stderr when a thread could not start.
  int run(const std::atomic<bool>& stop, double duration_s = 0.0);

  [[nodiscard]] NodeCounts counts() const noexcept;
  [[nodiscard]] const runtime::Pipeline& pipeline() const noexcept { return *pipeline_; }
  // The one-line status ("in 10.0 Hz, out 10.0 Hz, e2e p50 ..."), from two count snapshots.
  [[nodiscard]] static std::string status_line(const NodeCounts& now, const NodeCounts& before,
                                               double seconds);
  // The end-of-run report: the pipeline's table and the node's counters.
  [[nodiscard]] static std::string report(const NodeCounts& c);

 private:
  struct Dds;  // the participant, topics, reader and writers, and the pre-sized samples
  struct Counters {
    runtime::Counter clouds_taken, clouds_no_slot, clouds_stale_stamp, clouds_unknown_frame,
        points_non_finite, points_out_of_grid, points_over_capacity, points_intensity_clamped,
        clouds_intensity_filled, published, publish_failed, objects_published;
    std::array<runtime::Counter, kCloudFaults> rejected_by{};
    runtime::LatencyHistogram take_to_publish;
    runtime::LatencyHistogram stamp_to_publish;
  };
  Node();

  void reader_loop() noexcept;
  void writer_loop() noexcept;
  void ingest(std::int64_t taken_ns) noexcept;
  void publish_status(const NodeCounts& now, const NodeCounts& before, double seconds);

  NodeOptions options_;
  std::unique_ptr<runtime::Pipeline> pipeline_;
  std::unique_ptr<Dds> dds_;
  std::unique_ptr<Counters> counters_;
  dds::IntensityOptions intensity_;  // its field views options_.intensity_field
  dds::PointBox grid_;               // the model's grid: points outside are culled on copy
  FrameTable frames_;                // accepted frame ids -> their transform into the model's
  BoxTransform to_output_;           // boxes: the model's frame -> the published frame
  std::string output_frame_;         // the published frame_id
  std::atomic<bool> stop_threads_{false};
  std::uint64_t next_id_ = 0;
  std::int64_t last_log_ns_ = 0;
  std::int64_t last_frame_log_ns_ = 0;
};

}  // namespace mixsup::node
