#include "mixsup/runtime/pipeline.hpp"

#include <chrono>
#include <cstdio>
#include <exception>
#include <pthread.h>
#include <utility>

namespace mixsup::runtime {
namespace {

// The detection pool: the worker produces, the host consumes in order (no skipping: every set
// is published unless the host falls behind by a whole queue, which latest-wins then counts).
SlotPoolConfig detection_pool_config(const PipelineConfig& c, std::int32_t post_max) {
  return {c.detection_slots, static_cast<std::uint32_t>(post_max), c.detection_queue_depth, 0,
          false};
}

SlotPoolConfig frames_config(const PipelineConfig& c, std::int32_t max_points) {
  SlotPoolConfig f =
      frame_pool_config(static_cast<std::uint32_t>(max_points), c.deadline_ns, c.frame_queue_depth);
  // The pool's minimum by default: a deep queue skipping to the newest holds one slot more.
  f.slots = c.frame_slots != 0 ? c.frame_slots
                               : c.frame_queue_depth + (c.frame_queue_depth > 1 ? 3U : 2U);
  return f;
}

StartError fail(Status s, std::string message) {
  return {s, std::move(message)};
}

std::string what_failed(std::string_view what, Status s) {
  return std::string(what) + ": " + std::string(describe(s));
}

std::uint64_t nonneg(std::int32_t v) {
  return v > 0 ? static_cast<std::uint64_t>(v) : 0U;
}

}  // namespace

std::int64_t steady_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

StartError Pipeline::create(model::FrozenDetector model, const PipelineConfig& config,
                            std::unique_ptr<Pipeline>& out) {
  std::unique_ptr<Pipeline> p(new Pipeline());
  p->model_.emplace(std::move(model));
  model::FrozenDetector& m = *p->model_;
  std::size_t bytes = 0;
  for (const weights::TensorInfo& t : m.file.tensors()) {
    bytes += t.bytes;
  }
  const TensorLookup lookup = [&m](std::string_view name) {
    const weights::TensorInfo* t = m.file.find(name);
    return t == nullptr ? std::span<const float>{} : t->floats();
  };
  StartError e = p->build(m.config, m.graph, lookup, config);
  if (!e.ok()) {
    return e;
  }
  p->weights_note_ = std::string(m.file.memory_mapped() ? "memory-mapped weights file"
                                                        : "weights file read into its buffer") +
                     ": " + std::to_string(m.file.tensors().size()) + " tensors, " +
                     std::to_string(bytes) + " bytes, read in place (not in the arena)";
  out = std::move(p);
  return {};
}

StartError Pipeline::create(const detectors::Config& model_config, nn::Graph graph,
                            const TensorLookup& tensors, const PipelineConfig& config,
                            std::unique_ptr<Pipeline>& out) {
  std::size_t count = 0;
  std::size_t bytes = 0;
  for (const nn::ParamSpec& spec : graph.frozen_params()) {
    ++count;
    bytes += tensors(spec.name).size_bytes();
  }
  std::unique_ptr<Pipeline> p(new Pipeline());
  StartError e = p->build(model_config, std::move(graph), tensors, config);
  if (!e.ok()) {
    return e;
  }
  p->weights_note_ = "weights: the caller's tensors: " + std::to_string(count) + " tensors, " +
                     std::to_string(bytes) + " bytes, read in place (not in the arena)";
  out = std::move(p);
  return {};
}

StartError Pipeline::build(const detectors::Config& model_config, nn::Graph graph,
                           const TensorLookup& tensors, const PipelineConfig& config) {
  config_ = config;
  detectors::Config mc = model_config;
  if (config.max_points < 0) {
    return fail(Status::invalid_argument, "max_points must be >= 0");
  }
  if (config.max_points > 0) {
    mc.capacity.max_points = config.max_points;
  }
  if (const std::string_view problem = detectors::validate(mc); !problem.empty()) {
    return fail(Status::invalid_argument, "model config: " + std::string(problem));
  }
  config_.max_points = mc.capacity.max_points;
  if (const char* problem = detectors::check(config.output); problem != nullptr) {
    return fail(Status::invalid_argument, std::string("output: ") + problem);
  }
  const auto post_max_objects = static_cast<std::size_t>(mc.decode.post_max);
  if (config_.output.max_objects == 0 || config_.output.max_objects > post_max_objects) {
    config_.output.max_objects = post_max_objects;
  }
  const SlotPoolConfig fc = frames_config(config_, mc.capacity.max_points);
  const SlotPoolConfig dc = detection_pool_config(config_, mc.decode.post_max);
  if (validate(fc) != Status::ok) {
    return fail(Status::invalid_argument,
                "frame pool: frame_slots must be >= frame_queue_depth + 2 (+1 for a deep queue) "
                "and the depth a power of two");
  }
  if (validate(dc) != Status::ok) {
    return fail(Status::invalid_argument,
                "detection pool: detection_slots must be >= detection_queue_depth + 2 and the "
                "depth a power of two");
  }
  try {
    inference_.emplace(mc, std::move(graph));
  } catch (const std::exception& e) {
    return fail(Status::invalid_argument, std::string("network: ") + e.what());
  }
  std::string problem;
  if (inference_->bind(tensors, &problem) != nn::Status::ok) {
    return fail(Status::invalid_argument, "weights: " + problem);
  }

  // The plan: every buffer of one frame through Inference, then the two pools.
  const detectors::Inference& inf = *inference_;
  const detectors::PillarBufferSizes ps = inf.pillar_sizes();
  const std::size_t cand = inf.decode_sizes().candidates;
  const auto post_max = static_cast<std::size_t>(mc.decode.post_max);
  MemoryPlan plan;
  Status s = Status::ok;
  auto add = [&](auto tag, std::string_view name, std::size_t count) {
    if (s == Status::ok) {
      s = plan.add_array<decltype(tag)>(name, count);
    }
  };
  add(float{}, "pillars.features", ps.features);
  add(std::int32_t{}, "pillars.pillar_of_point", ps.pillar_of_point);
  add(nn::BevCoord{}, "pillars.coords", ps.coords);
  add(std::int32_t{}, "pillars.cell_to_pillar", ps.cell_to_pillar);
  add(float{}, "pillars.sums", ps.pillar_sums);
  add(float{}, "graph.workspace", inf.graph_workspace_floats());
  add(float{}, "decode.logits", cand);
  add(std::int32_t{}, "decode.classes", cand);
  add(std::int32_t{}, "decode.pixels", cand);
  add(std::int32_t{}, "decode.order", cand);
  add(geometry::Box{}, "decode.boxes", cand);
  add(float{}, "decode.scores", cand);
  add(std::int32_t{}, "decode.nms_order", cand);
  add(std::int32_t{}, "decode.keep", cand);
  add(geometry::BevFootprint{}, "decode.footprints", cand);
  add(Detection{}, "decode.detections", post_max);
  // A two-stage model's second stage, sized by its K proposals and points per proposal.
  const detectors::RoiBufferSizes rs = inf.roi_sizes();
  if (mc.refine.enabled) {
    add(Detection{}, "roi.proposals", rs.proposals);
    add(float{}, "roi.grid", rs.grid);
    add(float{}, "roi.points", rs.points);
    add(std::int32_t{}, "roi.point_roi", rs.point_roi);
    add(std::int32_t{}, "roi.counts", rs.counts);
    add(std::int32_t{}, "roi.seen", rs.seen);
    add(std::uint64_t{}, "roi.cell_mask", rs.cell_mask);
    add(float{}, "roi.workspace", rs.workspace);
  }
  if (s == Status::ok) {
    s = FramePool::plan(plan, "frames", fc);
  }
  if (s == Status::ok) {
    s = DetectionPool<Detection>::plan(plan, "detections", dc);
  }
  if (s != Status::ok) {
    return fail(s, what_failed("memory plan", s));
  }
  if (config.max_arena_bytes > 0 && plan.total_bytes() > config.max_arena_bytes) {
    return fail(Status::invalid_argument,
                "the arena would need " + std::to_string(plan.total_bytes()) +
                    " bytes, over max_arena_bytes " + std::to_string(config.max_arena_bytes) +
                    " (fewer max_points or a smaller model fit)");
  }
  if (s = arena_.allocate(plan, {.lock_memory = config.lock_memory}); s != Status::ok) {
    return fail(s, what_failed("arena of " + std::to_string(plan.total_bytes()) + " bytes", s));
  }

  detectors::InferenceBuffers& b = buffers_;
  auto view = [&](std::string_view name, auto& span) {
    if (s == Status::ok) {
      s = arena_.view(name, span);
    }
  };
  view("pillars.features", b.pillars.features);
  view("pillars.pillar_of_point", b.pillars.pillar_of_point);
  view("pillars.coords", b.pillars.coords);
  view("pillars.cell_to_pillar", b.pillars.cell_to_pillar);
  view("pillars.sums", b.pillars.pillar_sums);
  view("graph.workspace", b.graph_workspace);
  view("decode.logits", b.decode.logits);
  view("decode.classes", b.decode.classes);
  view("decode.pixels", b.decode.pixels);
  view("decode.order", b.decode.order);
  view("decode.boxes", b.decode.boxes);
  view("decode.scores", b.decode.scores);
  view("decode.nms_order", b.decode.nms_order);
  view("decode.keep", b.decode.keep);
  view("decode.footprints", b.decode.footprints);
  view("decode.detections", b.detections);
  if (mc.refine.enabled) {
    view("roi.proposals", b.roi.proposals);
    view("roi.grid", b.roi.grid);
    view("roi.points", b.roi.points);
    view("roi.point_roi", b.roi.point_roi);
    view("roi.counts", b.roi.counts);
    view("roi.seen", b.roi.seen);
    view("roi.cell_mask", b.roi.cell_mask);
    view("roi.workspace", b.roi.workspace);
  }
  if (s == Status::ok) {
    s = frames_.bind(arena_, "frames", fc, stats_->frames);
  }
  if (s == Status::ok) {
    s = detections_.bind(arena_, "detections", dc, stats_->detections);
  }
  if (s != Status::ok) {
    return fail(s, what_failed("carving the arena", s));
  }
  // The pillariser needs an all -1 cell map and leaves it so.
  detectors::reset_cells(b.pillars.cell_to_pillar);
  return {};
}

Pipeline::~Pipeline() {
  stop();
}

const detectors::Config& Pipeline::model_config() const noexcept {
  return inference_->config();
}
const nn::GraphPlan& Pipeline::graph_plan() const noexcept {
  return inference_->graph_plan();
}

Status Pipeline::acquire_frame(FrameSlot& slot) noexcept {
  return frames_.acquire(slot);
}

Status Pipeline::submit_frame(FrameSlot& slot) noexcept {
  const std::int64_t now = steady_now_ns();
  if (slot.valid() && slot.header().stamp_ns == 0) {
    slot.header().stamp_ns = now;
  }
  return frames_.submit(slot, now);
}

Status Pipeline::submit_points(std::span<const geometry::Point> points, std::uint64_t id,
                               std::int64_t stamp_ns) noexcept {
  FrameSlot slot;
  if (const Status s = frames_.acquire(slot); s != Status::ok) {
    return s;
  }
  slot.append(points);
  slot.header().id = id;
  slot.header().stamp_ns = stamp_ns;
  return submit_frame(slot);
}

Status Pipeline::take_detections(DetectionSlot& slot) noexcept {
  return detections_.take(steady_now_ns(), slot);
}

Status Pipeline::wait_detections(DetectionSlot& slot, std::int64_t timeout_ns) noexcept {
  const std::uint32_t seen = detections_.ready_sequence();
  if (const Status s = detections_.take(steady_now_ns(), slot); s != Status::empty) {
    return s;
  }
  if (!detections_.wait_ready(seen, timeout_ns)) {
    return Status::empty;
  }
  return detections_.take(steady_now_ns(), slot);
}

void Pipeline::wake_detection_waiter() noexcept {
  detections_.wake_consumer();
}

Status Pipeline::release_detections(DetectionSlot& slot) noexcept {
  return detections_.release(slot);
}

Status Pipeline::process_one() noexcept {
  if (worker_active_.load(std::memory_order_acquire)) {
    return Status::invalid_argument;
  }
  FrameSlot frame;
  if (const Status s = frames_.take(steady_now_ns(), frame); s != Status::ok) {
    return s;
  }
  return run_frame(frame);
}

Status Pipeline::run_frame(FrameSlot& frame) noexcept {
  RuntimeStats& st = *stats_;
  Extra& ex = *extra_;
  detectors::Inference& inf = *inference_;
  const std::int64_t t0 = steady_now_ns();
  const std::uint64_t id = frame.header().id;
  const std::int64_t stamp = frame.header().stamp_ns;
  const std::int64_t sensor_stamp = frame.header().sensor_stamp_ns;
  st.stage(Stage::queue_wait).record_span(frame.header().submit_ns, t0);

  const detectors::PillarStats ps = inf.preprocess(frame.items(), buffers_);
  // The pillar buffers hold the frame now: its slot can go back to the producer at once.
  const Status released = frames_.release(frame);
  const std::int64_t t1 = steady_now_ns();
  st.stage(Stage::preprocess).record_span(t0, t1);
  st.points_nan_inf.add(nonneg(ps.rejected_non_finite));
  st.points_out_of_range.add(nonneg(ps.rejected_out_of_range));
  ex.points_in.add(nonneg(ps.points_in));
  ex.points_kept.add(nonneg(ps.points_kept));
  ex.points_over_point_capacity.add(nonneg(ps.dropped_point_capacity));
  ex.points_over_pillar_capacity.add(nonneg(ps.dropped_pillar_capacity));
  if (ps.points_kept == 0) {
    ex.frames_empty.add();
  }

  const nn::Status ns = inf.network(ps, buffers_);
  const std::int64_t t2 = steady_now_ns();
  st.stage(Stage::network).record_span(t1, t2);
  detectors::DecodeResult dr{};
  if (ns == nn::Status::ok) {
    dr = inf.postprocess(buffers_);
    st.stage(Stage::decode).record_span(t2, steady_now_ns());
  }
  if (ns != nn::Status::ok || dr.status != nn::Status::ok) {
    st.frames_invalid.add();
    ex.frames_network_failed.add();
    st.frames_processed.add();
    return released;
  }

  detectors::CleanStats cs;
  const std::size_t kept = detectors::clean_detections(
      std::span<Detection>(buffers_.detections.data(), dr.count), config_.output, cs);
  ex.detections_non_finite.add(cs.non_finite);
  ex.detections_below_score.add(cs.below_score);
  ex.detections_duplicate.add(cs.duplicates);
  ex.detections_capped.add(cs.capped);
  if (cs.capped > 0) {
    ex.frames_capped.add();
  }

  DetectionSlot out;
  if (detections_.acquire(out) == Status::ok) {
    out.append(std::span<const Detection>(buffers_.detections.data(), kept));
    out.header().id = id;
    out.header().stamp_ns = stamp;
    out.header().sensor_stamp_ns = sensor_stamp;
    ex.detections_out.add(out.header().count);
    (void)detections_.submit(out, steady_now_ns());
  }
  st.stage(Stage::end_to_end).record_span(stamp, steady_now_ns());
  st.frames_processed.add();
  return released;
}

void Pipeline::worker_loop() noexcept {
  // Named, so top -H, perf and /proc/<pid>/task/*/comm show it (an observer may rename it).
  (void)pthread_setname_np(pthread_self(), "mixsup-worker");
  if (config_.observer != nullptr) {
    config_.observer->on_start();
  }
  while (!stop_.load(std::memory_order_acquire)) {
    // The sequence is read before looking, so a frame submitted after the look wakes the wait.
    const std::uint32_t seen = frames_.ready_sequence();
    FrameSlot frame;
    if (frames_.take(steady_now_ns(), frame) != Status::ok) {
      (void)frames_.wait_ready(seen, config_.idle_wait_ns);
      continue;
    }
    if (config_.observer != nullptr) {
      config_.observer->before_frame();
    }
    (void)run_frame(frame);
    if (config_.observer != nullptr) {
      config_.observer->after_frame(stats_->frames_processed.value());
    }
  }
  if (config_.observer != nullptr) {
    config_.observer->on_stop();
  }
}

StartError Pipeline::start() {
  if (worker_.joinable()) {
    return fail(Status::invalid_argument, "the worker is already running");
  }
  stop_.store(false, std::memory_order_release);
  worker_active_.store(true, std::memory_order_release);
  try {
    worker_ = std::thread([this] { worker_loop(); });
  } catch (const std::exception& e) {
    worker_active_.store(false, std::memory_order_release);
    return fail(Status::invalid_argument, std::string("worker thread: ") + e.what());
  }
  return {};
}

void Pipeline::stop() noexcept {
  if (!worker_.joinable()) {
    return;
  }
  stop_.store(true, std::memory_order_release);
  frames_.wake_consumer();
  worker_.join();
  worker_active_.store(false, std::memory_order_release);
}

PipelineCounts Pipeline::counts() const noexcept {
  PipelineCounts c;
  c.base = snapshot(*stats_);
  const Extra& ex = *extra_;
  c.points_in = ex.points_in.value();
  c.worker_sleeps = frames_.doorbell().sleeps();
  c.host_wait_sleeps = detections_.doorbell().sleeps();
  c.points_kept = ex.points_kept.value();
  c.points_over_point_capacity = ex.points_over_point_capacity.value();
  c.points_over_pillar_capacity = ex.points_over_pillar_capacity.value();
  c.frames_network_failed = ex.frames_network_failed.value();
  c.frames_empty = ex.frames_empty.value();
  c.detections_out = ex.detections_out.value();
  c.detections_non_finite = ex.detections_non_finite.value();
  c.detections_below_score = ex.detections_below_score.value();
  c.detections_duplicate = ex.detections_duplicate.value();
  c.detections_capped = ex.detections_capped.value();
  c.frames_capped = ex.frames_capped.value();
  return c;
}

std::string Pipeline::format_plan() const {
  std::string out = "arena (one allocation";
  out += arena_.locked() ? ", mlocked" : (config_.lock_memory ? ", mlock failed" : "");
  out += "):\n";
  out += arena_.plan().format();
  out += weights_note_ + "\n";
  out += "graph activation plan (floats; inside graph.workspace):\n";
  out += inference_->graph_plan().to_string();
  return out;
}

std::string format(const PipelineCounts& c) {
  std::string out = format(c.base);
  char line[320];
  const int n = std::snprintf(
      line, sizeof line,
      "pillariser: points in %llu, kept %llu, over point capacity %llu, over pillar capacity "
      "%llu; frames empty %llu, network failed %llu; detections out %llu\n",
      static_cast<unsigned long long>(c.points_in), static_cast<unsigned long long>(c.points_kept),
      static_cast<unsigned long long>(c.points_over_point_capacity),
      static_cast<unsigned long long>(c.points_over_pillar_capacity),
      static_cast<unsigned long long>(c.frames_empty),
      static_cast<unsigned long long>(c.frames_network_failed),
      static_cast<unsigned long long>(c.detections_out));
  if (n > 0) {
    out.append(line, static_cast<std::size_t>(n) < sizeof line ? static_cast<std::size_t>(n)
                                                               : sizeof line - 1);
  }
  const int m = std::snprintf(
      line, sizeof line,
      "output: detections dropped: below min score %llu, duplicates across classes %llu, "
      "non-finite %llu, over the cap %llu (in %llu frames)\n",
      static_cast<unsigned long long>(c.detections_below_score),
      static_cast<unsigned long long>(c.detections_duplicate),
      static_cast<unsigned long long>(c.detections_non_finite),
      static_cast<unsigned long long>(c.detections_capped),
      static_cast<unsigned long long>(c.frames_capped));
  if (m > 0) {
    out.append(line, static_cast<std::size_t>(m) < sizeof line ? static_cast<std::size_t>(m)
                                                               : sizeof line - 1);
  }
  return out;
}

}  // namespace mixsup::runtime
