#include "mixsup/node/node.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <thread>
#include <utility>
#include <vector>

#include "mixsup/dds/detections.hpp"
#include "mixsup/dds/diagnostics.hpp"
#include "mixsup/dds/entities.hpp"
#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"
#include "mixsup/dds/time.hpp"

#include "report.hpp"
#include "thread_setup.hpp"

namespace mixsup::node {

namespace {

constexpr std::int64_t kReaderWaitNs = 100'000'000;  // how soon a stop request is seen
constexpr std::int64_t kWriterWaitNs = 100'000'000;  // as kReaderWaitNs, for the writer
constexpr std::int64_t kLogEveryNs = 1'000'000'000;  // rate limit of the bad-cloud log line
constexpr std::size_t kStatusTextBytes = 512;

static_assert(static_cast<std::size_t>(dds::CloudFault::missing_intensity) < kCloudFaults);

// The sensor's clock (ROS 2 stamps are system time), for stamp ages; clock_gettime takes no
// lock and allocates nothing.
std::int64_t system_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

class PinnedWorker : public runtime::WorkerObserver {
 public:
  PinnedWorker(int cpu, bool realtime, int priority) : cpu_(cpu), rt_(realtime), prio_(priority) {}
  void on_start() noexcept override { ok = setup_this_thread("worker", cpu_, rt_, prio_); }
  bool ok = true;

 private:
  int cpu_;
  bool rt_;
  int prio_;
};

// Two frames through the whole pipeline before serving: the first frame otherwise pays for
// page faults in the arena and the weights mapping (about 250 ms here instead of 60), long
// enough to drop the next clouds at 10 Hz. The frames are a lattice of points inside the grid.
std::string warm_up(runtime::Pipeline& p) {
  const detectors::PillarGrid& g = p.model_config().grid;
  std::vector<geometry::Point> points;
  for (float x = g.x_min + 0.5F; x < g.x_max; x += 1.0F) {
    for (float y = g.y_min + 0.5F; y < g.y_max; y += 1.0F) {
      points.push_back({x, y, 0.5F * (g.z_min + g.z_max), 0.5F});
    }
  }
  for (std::uint64_t i = 0; i < 2; ++i) {
    runtime::DetectionSlot out;
    if (p.submit_points(points, i) != runtime::Status::ok ||
        p.process_one() != runtime::Status::ok || p.take_detections(out) != runtime::Status::ok ||
        p.release_detections(out) != runtime::Status::ok) {
      return "the warm-up frame did not go through the pipeline";
    }
  }
  return {};
}

}  // namespace

struct Node::Dds {
  dds::Participant participant;
  dds::Topic input, output, status, diagnostics;
  dds::Reader reader;
  dds::Writer writer, status_writer, diagnostics_writer;
  dds::Sample<dds::PointCloud2Msg> cloud;
  dds::Sample<dds::DetectedObjectsMsg> objects;
  dds::Sample<dds::NodeStatusMsg> status_msg;
  dds::Sample<dds::DiagnosticArrayMsg> diagnostics_msg;
  std::unique_ptr<PinnedWorker> worker;
};

Node::Node() : counters_(std::make_unique<Counters>()) {}

Node::~Node() {
  stop_threads_.store(true);
  if (pipeline_ && pipeline_->running()) {
    pipeline_->stop();
  }
}

std::string Node::create(const NodeOptions& o, std::unique_ptr<Node>& out) {
  out.reset();
  if (o.deadline_ms < 0 || o.deadline_ms > kMaxDeadlineMs) {
    return "--deadline-ms " + std::to_string(o.deadline_ms) + " is outside [0, " +
           std::to_string(kMaxDeadlineMs) + "]";
  }
  if (o.realtime) {
    const int lo = sched_get_priority_min(SCHED_FIFO);
    const int hi = sched_get_priority_max(SCHED_FIFO);
    if (o.priority - 1 < lo || o.priority + 1 > hi) {
      return "--priority " + std::to_string(o.priority) + " with --realtime must lie in [" +
             std::to_string(lo + 1) + ", " + std::to_string(hi - 1) +
             "] (the reader runs at priority + 1, the writer at priority - 1)";
    }
  }
  std::unique_ptr<Node> n(new Node());
  n->options_ = o;
  n->intensity_ = {.scale = o.intensity_scale,
                   .field = n->options_.intensity_field,
                   .missing = o.refuse_missing_intensity ? dds::MissingIntensity::refuse
                                                         : dds::MissingIntensity::fill,
                   .fill = o.intensity_fill};
  if (const char* e = dds::check(n->intensity_); e != nullptr) {
    return e;
  }
  n->dds_ = std::make_unique<Dds>();
  Dds& d = *n->dds_;

  model::FrozenDetector model;
  weights::LoadOptions load;
  load.use_mmap = o.weights_mmap && !o.lock_memory;
  if (const weights::Error e = model::load_frozen_detector(o.weights, model, load); !e.ok()) {
    return "cannot load weights: " + e.message();
  }
  runtime::PipelineConfig pc;
  pc.max_points = o.max_points;
  pc.max_arena_bytes = o.max_arena_bytes;
  pc.deadline_ns = o.deadline_ms * 1'000'000;
  pc.output = {.min_score = o.min_score,
               .duplicate_distance = o.duplicate_distance,
               .duplicate_iou = o.duplicate_iou,
               .max_objects = o.max_objects};
  if (o.worker_cpu >= 0 || o.realtime) {
    d.worker = std::make_unique<PinnedWorker>(o.worker_cpu, o.realtime, o.priority);
    pc.observer = d.worker.get();
  }
  const std::uint32_t max_objects = static_cast<std::uint32_t>(model.config.decode.post_max);
  if (const runtime::StartError e = runtime::Pipeline::create(std::move(model), pc, n->pipeline_);
      !e.ok()) {
    return o.weights + ": " + e.message;
  }

  // Frames: the vehicle frame (z - mount height) and every sensor mount, composed once.
  const double model_height = n->pipeline_->model_config().sensor.mount_height;
  n->output_frame_ = o.output_frame.empty() ? o.frame_id : o.output_frame;
  bool output_known = n->output_frame_ == o.frame_id;
  n->to_output_ = model_to_frame(nullptr, model_height);
  if (std::string e = n->frames_.add(o.frame_id, sensor_to_model(SensorMount{}, model_height));
      !e.empty()) {
    return "--frame-id: " + e;
  }
  for (const std::string& text : o.sensor_mounts) {
    SensorMount mount;
    if (std::string e = parse_mount(text, mount); !e.empty()) {
      return "--sensor-mount: " + e;
    }
    if (std::string e = n->frames_.add(mount.frame_id, sensor_to_model(mount, model_height));
        !e.empty()) {
      return "--sensor-mount: " + e +
             (mount.frame_id == o.frame_id ? " (it is the vehicle frame)" : "");
    }
    if (mount.frame_id == n->output_frame_) {
      n->to_output_ = model_to_frame(&mount, model_height);
      output_known = true;
    }
  }
  if (!output_known) {
    return "--output-frame " + o.output_frame + ": neither the vehicle frame (" + o.frame_id +
           ") nor a --sensor-mount frame";
  }

  const detectors::PillarGrid& g = n->pipeline_->model_config().grid;
  n->grid_ = {.x_min = g.x_min,
              .x_max = g.x_max,
              .y_min = g.y_min,
              .y_max = g.y_max,
              .z_min = g.z_min,
              .z_max = g.z_max};

  if (const std::string e = warm_up(*n->pipeline_); !e.empty()) {
    return e;
  }

  auto fail = [](const char* what, const dds::DdsError& e) {
    return std::string(what) + ": " + e.message;
  };
  if (auto e = dds::Participant::create(o.domain, d.participant); !e.ok()) {
    return fail("DDS participant", e);
  }
  if (auto e =
          dds::Topic::create(d.participant, dds::TypeSupport<dds::PointCloud2Msg>::descriptor(),
                             o.input_topic, d.input);
      !e.ok()) {
    return fail("input topic", e);
  }
  if (auto e =
          dds::Topic::create(d.participant, dds::TypeSupport<dds::DetectedObjectsMsg>::descriptor(),
                             o.output_topic, d.output);
      !e.ok()) {
    return fail("output topic", e);
  }
  if (auto e = dds::Topic::create(d.participant, dds::TypeSupport<dds::NodeStatusMsg>::descriptor(),
                                  o.status_topic, d.status);
      !e.ok()) {
    return fail("status topic", e);
  }
  if (auto e =
          dds::Reader::create(d.participant, d.input, {.reliable = false, .depth = 1}, d.reader);
      !e.ok()) {
    return fail("input reader", e);
  }
  if (auto e =
          dds::Writer::create(d.participant, d.output, {.reliable = true, .depth = 1}, d.writer);
      !e.ok()) {
    return fail("output writer", e);
  }
  if (auto e = dds::Writer::create(d.participant, d.status, {.reliable = false, .depth = 1},
                                   d.status_writer);
      !e.ok()) {
    return fail("status writer", e);
  }
  // ROS 2 tools subscribe to /diagnostics reliably (rclcpp's default QoS): so it is written.
  if (!o.diagnostics_topic.empty()) {
    if (auto e = dds::Topic::create(d.participant,
                                    dds::TypeSupport<dds::DiagnosticArrayMsg>::descriptor(),
                                    o.diagnostics_topic, d.diagnostics);
        !e.ok()) {
      return fail("diagnostics topic", e);
    }
    if (auto e = dds::Writer::create(d.participant, d.diagnostics, {.reliable = true, .depth = 1},
                                     d.diagnostics_writer);
        !e.ok()) {
      return fail("diagnostics writer", e);
    }
  }
  // Sized once: Cyclone deserialises into these and reuses their buffers.
  if (!dds::reserve_point_cloud(d.cloud.get(), o.max_cloud_bytes / 16)) {
    return "--max-cloud-bytes " + std::to_string(o.max_cloud_bytes) + " is too large";
  }
  dds::reserve_detected_objects(d.objects.get(), max_objects);
  dds::reserve_string(d.status_msg->header.frame_id, kStatusTextBytes);
  (void)dds::copy_string(d.status_msg->header.frame_id, kStatusTextBytes, o.frame_id.c_str());
  dds::reserve_string(d.status_msg->drops, kStatusTextBytes);
  out = std::move(n);
  return {};
}

void Node::ingest(std::int64_t taken_ns) noexcept {
  const dds::PointCloud2Msg& msg = dds_->cloud.get();
  const std::int64_t stamp = dds::to_ns(msg.header.stamp);
  if (options_.deadline_ms > 0 && stamp > 0 &&
      system_now_ns() - stamp > options_.deadline_ms * 1'000'000) {
    counters_->clouds_stale_stamp.add();
    return;
  }
  dds::CloudLayout layout;
  const dds::CloudFault fault =
      dds::parse_layout(msg, options_.max_cloud_points, layout, intensity_);
  if (fault != dds::CloudFault::none) {
    counters_->rejected_by[static_cast<std::size_t>(fault)].add();
    if (taken_ns - last_log_ns_ >= kLogEveryNs) {
      last_log_ns_ = taken_ns;
      std::fprintf(stderr,
                   "mixsup-node: refused a cloud on %s: %s (more are counted, not logged)\n",
                   options_.input_topic.c_str(), dds::to_string(fault));
    }
    return;
  }
  const dds::PointTransform* to_model = frames_.find(msg.header.frame_id);
  if (to_model == nullptr) {
    counters_->clouds_unknown_frame.add();
    if (taken_ns - last_frame_log_ns_ >= kLogEveryNs) {
      last_frame_log_ns_ = taken_ns;
      std::fprintf(stderr,
                   "mixsup-node: refused a cloud on %s: frame_id \"%.63s\" has no sensor mount "
                   "(--sensor-mount; more are counted, not logged)\n",
                   options_.input_topic.c_str(),
                   msg.header.frame_id != nullptr ? msg.header.frame_id : "");
    }
    return;
  }
  runtime::FrameSlot slot;
  if (pipeline_->acquire_frame(slot) != runtime::Status::ok) {
    counters_->clouds_no_slot.add();
    return;
  }
  // Culled to the model's grid while copied: the slot's room holds in-grid points only, so a
  // dense cloud cannot lose an in-grid sector to the points before it.
  dds::ReadStats read;
  (void)dds::read_points(msg, layout, *to_model, grid_, slot.storage(), read);
  slot.set_count(read.written + read.over_capacity);
  counters_->points_non_finite.add(read.non_finite);
  counters_->points_out_of_grid.add(read.outside);
  counters_->points_over_capacity.add(read.over_capacity);
  counters_->points_intensity_clamped.add(read.intensity_clamped);
  if (layout.intensity_type == 0) {
    counters_->clouds_intensity_filled.add();
  }
  slot.header().id = ++next_id_;
  slot.header().sensor_stamp_ns = stamp;
  slot.header().stamp_ns = taken_ns;
  (void)pipeline_->submit_frame(slot);
}

void Node::reader_loop() noexcept {
  (void)setup_this_thread("reader", options_.reader_cpu, options_.realtime, options_.priority + 1);
  dds_sample_info_t info{};
  while (!stop_threads_.load(std::memory_order_relaxed)) {
    if (!dds_->reader.wait(kReaderWaitNs)) {
      continue;
    }
    // Bounded: keep-last 1 holds at most one sample; the cap only guards a misbehaving reader.
    for (int i = 0; i < 16; ++i) {
      if (dds_->reader.take_one(dds_->cloud.ptr(), info) <= 0) {
        break;
      }
      if (info.valid_data) {
        counters_->clouds_taken.add();
        ingest(runtime::steady_now_ns());
      }
    }
  }
}

void Node::writer_loop() noexcept {
  (void)setup_this_thread("writer", options_.writer_cpu, options_.realtime, options_.priority - 1);
  dds::DetectedObjectsMsg& msg = dds_->objects.get();
  while (true) {
    runtime::DetectionSlot slot;
    if (pipeline_->wait_detections(slot, kWriterWaitNs) != runtime::Status::ok) {
      if (stop_threads_.load(std::memory_order_acquire)) {
        break;
      }
      continue;
    }
    const std::int64_t stamp = slot.header().sensor_stamp_ns;
    if (!to_output_.identity) {  // from the model's frame into the published one
      for (detectors::Detection& d : slot.items()) {
        to_output_.center.apply(d.box.x, d.box.y, d.box.z);
        d.box.yaw += to_output_.yaw;
      }
    }
    const std::size_t n =
        dds::fill_detected_objects(slot.items(), stamp, output_frame_.c_str(), msg,
                                   pipeline_->model_config().backbone.direction_bins == 2);
    const std::int64_t taken_ns = slot.header().stamp_ns;
    (void)pipeline_->release_detections(slot);
    if (dds_->writer.write(&msg).ok()) {
      counters_->published.add();
      counters_->objects_published.add(n);
      counters_->take_to_publish.record_span(taken_ns, runtime::steady_now_ns());
      if (stamp > 0) {
        counters_->stamp_to_publish.record_span(stamp, system_now_ns());
      }
    } else {
      counters_->publish_failed.add();
    }
  }
}

NodeCounts Node::counts() const noexcept {
  NodeCounts c;
  c.pipeline = pipeline_->counts();
  c.clouds_taken = counters_->clouds_taken.value();
  for (std::size_t i = 0; i < kCloudFaults; ++i) {
    c.rejected_by[i] = counters_->rejected_by[i].value();
    c.clouds_rejected += c.rejected_by[i];
  }
  c.clouds_no_slot = counters_->clouds_no_slot.value();
  c.clouds_stale_stamp = counters_->clouds_stale_stamp.value();
  c.clouds_unknown_frame = counters_->clouds_unknown_frame.value();
  c.clouds_rejected += c.clouds_unknown_frame;
  c.points_non_finite = counters_->points_non_finite.value();
  c.points_out_of_grid = counters_->points_out_of_grid.value();
  c.points_over_capacity = counters_->points_over_capacity.value();
  c.points_intensity_clamped = counters_->points_intensity_clamped.value();
  c.clouds_intensity_filled = counters_->clouds_intensity_filled.value();
  c.published = counters_->published.value();
  c.publish_failed = counters_->publish_failed.value();
  c.objects_published = counters_->objects_published.value();
  c.take_to_publish = counters_->take_to_publish.summarize();
  c.stamp_to_publish = counters_->stamp_to_publish.summarize();
  return c;
}

void Node::publish_status(const NodeCounts& now, const NodeCounts& before, double seconds) {
  dds::NodeStatusMsg& s = dds_->status_msg.get();
  dds::from_ns(system_now_ns(), s.header.stamp);
  s.frames_in = now.clouds_taken;
  s.frames_out = now.published;
  s.frames_dropped = frames_dropped(now);
  s.clouds_rejected = now.clouds_rejected;
  const double dt = seconds > 0.0 ? seconds : 1.0;
  s.input_hz = static_cast<float>(static_cast<double>(now.clouds_taken - before.clouds_taken) / dt);
  s.output_hz = static_cast<float>(static_cast<double>(now.published - before.published) / dt);
  s.latency_p50_ms = static_cast<float>(static_cast<double>(now.take_to_publish.p50_ns) * 1e-6);
  s.latency_p99_ms = static_cast<float>(static_cast<double>(now.take_to_publish.p99_ns) * 1e-6);
  (void)dds::copy_string(s.drops, kStatusTextBytes, drops_text(now).c_str());
  (void)dds_->status_writer.write(&s);
  if (!options_.diagnostics_topic.empty()) {
    const dds::Diagnostic d = diagnostic(now, before, seconds, options_.weights);
    dds::fill_diagnostic_array(std::span<const dds::Diagnostic>(&d, 1), system_now_ns(),
                               options_.frame_id.c_str(), dds_->diagnostics_msg.get());
    (void)dds_->diagnostics_writer.write(dds_->diagnostics_msg.ptr());
  }
}

int Node::run(const std::atomic<bool>& stop, double duration_s) {
  if (const runtime::StartError e = pipeline_->start(); !e.ok()) {
    std::fprintf(stderr, "mixsup-node: cannot start the worker: %s\n", e.message.c_str());
    return 1;
  }
  stop_threads_.store(false);
  std::thread reader;
  std::thread writer;
  try {
    reader = std::thread([this] { reader_loop(); });
    writer = std::thread([this] { writer_loop(); });
  } catch (const std::system_error& e) {
    std::fprintf(stderr, "mixsup-node: cannot start a thread: %s\n", e.what());
    stop_threads_.store(true, std::memory_order_release);
    pipeline_->wake_detection_waiter();
    if (reader.joinable()) {
      reader.join();
    }
    pipeline_->stop();
    return 1;
  }
  if (options_.lock_memory && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "mixsup-node: mlockall failed: %s (running unlocked)\n",
                 std::strerror(errno));
  }

  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  Clock::time_point last = start;
  NodeCounts before = counts();
  const auto period = std::chrono::duration<double>(options_.status_period_s);
  while (!stop.load()) {
    // Until the next status line, but at most 100 ms: how soon a stop request is seen. Each
    // wake-up of an idle node costs a context switch; this loop adds 10 a second.
    const auto until_status =
        std::chrono::duration_cast<Clock::duration>(period) - (Clock::now() - last);
    std::this_thread::sleep_for(std::clamp<Clock::duration>(
        until_status, std::chrono::milliseconds(1), std::chrono::milliseconds(100)));
    const Clock::time_point t = Clock::now();
    if (duration_s > 0.0 && std::chrono::duration<double>(t - start).count() >= duration_s) {
      break;
    }
    if (t - last >= period) {
      const double seconds = std::chrono::duration<double>(t - last).count();
      const NodeCounts now = counts();
      if (!options_.quiet) {
        std::printf("%s\n", status_line(now, before, seconds).c_str());
        std::fflush(stdout);
      }
      publish_status(now, before, seconds);
      before = now;
      last = t;
    }
  }
  // The worker first, so the writer publishes every detection set the worker made.
  pipeline_->stop();
  stop_threads_.store(true, std::memory_order_release);
  pipeline_->wake_detection_waiter();
  reader.join();
  writer.join();
  if (dds_->worker && !dds_->worker->ok) {
    std::fprintf(stderr, "mixsup-node: could not pin / raise the worker thread\n");
  }
  return 0;
}

}  // namespace mixsup::node
