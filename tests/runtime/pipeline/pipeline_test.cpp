// The pipeline against detectors::Inference (what `mixsup detect` runs) on the same weights
// file and frames, hostile frames, the arena's plan, start-up refusals, and the worker thread.

#include "mixsup/runtime/pipeline.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/inference.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/testing/threads.hpp"

#include "pipeline_fixture.hpp"

namespace mixsup::runtime {
namespace {

using testing::synthetic_frame;
using testing::tiny_config;

class PipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    path_ = new std::filesystem::path(testing::write_random_weights(tiny_config(), "pipeline", 11));
  }
  static void TearDownTestSuite() {
    std::filesystem::remove(*path_);
    delete path_;
  }

  static model::FrozenDetector load() {
    model::FrozenDetector m;
    const weights::Error e = model::load_frozen_detector(*path_, m);
    EXPECT_TRUE(e.ok()) << e.message();
    return m;
  }
  static std::unique_ptr<Pipeline> make(const PipelineConfig& pc = {}) {
    std::unique_ptr<Pipeline> p;
    const StartError e = Pipeline::create(load(), pc, p);
    EXPECT_TRUE(e.ok()) << e.message;
    return p;
  }

  // What `mixsup detect` does with the same file: Inference on heap buffers.
  struct Reference {
    model::FrozenDetector model = load();
    detectors::Inference inference{model.config, model.graph};
    std::unique_ptr<detectors::InferenceStorage> storage;
    Reference() {
      std::string problem;
      EXPECT_EQ(inference.bind(
                    [&](std::string_view name) {
                      const weights::TensorInfo* t = model.file.find(name);
                      return t == nullptr ? std::span<const float>{} : t->floats();
                    },
                    &problem),
                nn::Status::ok)
          << problem;
      storage = std::make_unique<detectors::InferenceStorage>(inference);
    }
    std::vector<Detection> run(std::span<const geometry::Point> points) {
      const detectors::InferenceResult r = inference.run(points, storage->buffers());
      EXPECT_EQ(r.status, nn::Status::ok);
      return {r.detections.begin(), r.detections.end()};
    }
  };

  static std::filesystem::path* path_;
};
std::filesystem::path* PipelineTest::path_ = nullptr;

void expect_same(std::span<const Detection> got, std::span<const Detection> want,
                 std::uint64_t frame) {
  ASSERT_EQ(got.size(), want.size()) << "frame " << frame;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const geometry::Box& a = got[i].box;
    const geometry::Box& b = want[i].box;
    const float ga[] = {a.x, a.y, a.z, a.l, a.w, a.h, a.yaw};
    const float gb[] = {b.x, b.y, b.z, b.l, b.w, b.h, b.yaw};
    for (int k = 0; k < 7; ++k) {
      EXPECT_NEAR(ga[k], gb[k], 1e-4F) << "frame " << frame << " detection " << i << " field " << k;
    }
    EXPECT_EQ(got[i].cls, want[i].cls) << "frame " << frame << " detection " << i;
    EXPECT_NEAR(got[i].score, want[i].score, 1e-6F) << "frame " << frame << " detection " << i;
  }
}

// Submits `points`, processes on this thread, takes the detection set.
std::vector<Detection> run_one(Pipeline& p, std::span<const geometry::Point> points,
                               std::uint64_t id) {
  EXPECT_EQ(p.submit_points(points, id), Status::ok);
  EXPECT_EQ(p.process_one(), Status::ok);
  DetectionSlot slot;
  EXPECT_EQ(p.take_detections(slot), Status::ok);
  std::vector<Detection> out;
  if (slot.valid()) {
    EXPECT_EQ(slot.header().id, id);
    out.assign(slot.items().begin(), slot.items().end());
    EXPECT_EQ(p.release_detections(slot), Status::ok);
  }
  return out;
}

TEST_F(PipelineTest, DetectionsEqualInferenceOnTheSameWeights) {
  const std::unique_ptr<Pipeline> p = make();
  ASSERT_TRUE(p);
  Reference ref;
  std::size_t total = 0;
  for (std::uint64_t f = 1; f <= 12; ++f) {
    // Within capacity: beyond it the slot keeps the first max_points points while Inference
    // keeps the first max_points in-range ones (both counted, not the same points).
    const std::vector<geometry::Point> points = synthetic_frame(100 + f, 300 + 120 * f);
    const std::vector<Detection> got = run_one(*p, points, f);
    const std::vector<Detection> want = ref.run(points);
    expect_same(got, want, f);
    total += got.size();
  }
  EXPECT_GT(total, 12U);  // the comparison compared something
  const PipelineCounts c = p->counts();
  EXPECT_EQ(c.base.frames_processed, 12U);
  EXPECT_EQ(c.detections_out, total);
  EXPECT_EQ(c.base.latency[static_cast<std::size_t>(Stage::network)].count, 12U);
  EXPECT_EQ(c.base.latency[static_cast<std::size_t>(Stage::end_to_end)].count, 12U);
  EXPECT_GT(c.base.points_out_of_range, 0U);  // the synthetic ring reaches past the grid
}

TEST_F(PipelineTest, OutputStepIsCleanDetectionsOfTheInferencesDetections) {
  // The cap (5) below post_max (16); the random weights score 0.8 to 0.95, so 0.9 cuts some.
  PipelineConfig pc;
  pc.output = {
      .min_score = 0.9F, .duplicate_distance = 0.5F, .duplicate_iou = 0.3F, .max_objects = 5};
  const std::unique_ptr<Pipeline> p = make(pc);
  ASSERT_TRUE(p);
  Reference ref;
  detectors::CleanStats sum;
  std::size_t frames_capped = 0;
  std::size_t total = 0;
  for (std::uint64_t f = 1; f <= 12; ++f) {
    const std::vector<geometry::Point> points = synthetic_frame(200 + f, 400 + 100 * f);
    const std::vector<Detection> got = run_one(*p, points, f);
    std::vector<Detection> want = ref.run(points);
    detectors::CleanStats cs;
    want.resize(detectors::clean_detections(want, pc.output, cs));
    expect_same(got, want, f);
    EXPECT_LE(got.size(), 5U);
    for (const Detection& d : got) {
      EXPECT_GE(d.score, 0.9F);
    }
    sum.below_score += cs.below_score;
    sum.duplicates += cs.duplicates;
    sum.capped += cs.capped;
    frames_capped += cs.capped > 0 ? 1 : 0;
    total += got.size();
  }
  EXPECT_GT(total, 0U);
  const PipelineCounts c = p->counts();
  EXPECT_EQ(c.detections_out, total);
  EXPECT_EQ(c.detections_below_score, sum.below_score);
  EXPECT_EQ(c.detections_duplicate, sum.duplicates);
  EXPECT_EQ(c.detections_capped, sum.capped);
  EXPECT_EQ(c.frames_capped, frames_capped);
  EXPECT_EQ(c.detections_non_finite, 0U);
  EXPECT_GT(c.detections_below_score, 0U);
  EXPECT_NE(format(c).find("output: detections dropped: below min score"), std::string::npos);
}

TEST_F(PipelineTest, ProcessOneWithNothingWaitingIsEmpty) {
  const std::unique_ptr<Pipeline> p = make();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->process_one(), Status::empty);
  DetectionSlot slot;
  EXPECT_EQ(p->take_detections(slot), Status::empty);
}

TEST_F(PipelineTest, HostileFramesAreHandledAndCounted) {
  const std::unique_ptr<Pipeline> p = make();
  ASSERT_TRUE(p);
  Reference ref;
  const auto cap = static_cast<std::size_t>(p->config().max_points);
  ASSERT_EQ(cap, 2048U);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::uint64_t id = 0;

  // All NaN (and infinities): every point rejected as non-finite; the frame still completes.
  std::vector<geometry::Point> bad(1000, geometry::Point{nan, nan, nan, nan});
  for (std::size_t i = 0; i < bad.size(); i += 4) {
    bad[i] = {inf, 1.0F, -1.0F, 0.5F};
  }
  PipelineCounts before = p->counts();
  (void)run_one(*p, bad, ++id);
  PipelineCounts after = p->counts();
  EXPECT_EQ(after.base.points_nan_inf - before.base.points_nan_inf, 1000U);
  EXPECT_EQ(after.points_kept - before.points_kept, 0U);
  EXPECT_EQ(after.frames_empty - before.frames_empty, 1U);

  // 10x the point capacity: the slot keeps max_points, the rest is counted as truncated.
  std::vector<geometry::Point> flood(10 * cap);
  for (std::size_t i = 0; i < flood.size(); ++i) {  // a lattice over the grid: 40 x 40 pillars
    flood[i] = {0.16F + 0.32F * static_cast<float>(i % 40),
                -6.24F + 0.32F * static_cast<float>((i / 40) % 40), -1.0F, 0.5F};
  }
  before = after;
  (void)run_one(*p, flood, ++id);
  after = p->counts();
  EXPECT_EQ(after.base.points_over_capacity - before.base.points_over_capacity, 9 * cap);
  EXPECT_EQ(after.points_in - before.points_in, cap);
  // ... and those it keeps span more pillars than max_pillars (512): counted too.
  EXPECT_GT(after.points_over_pillar_capacity - before.points_over_pillar_capacity, 0U);

  // Every point in one pillar.
  const std::vector<geometry::Point> one(cap, geometry::Point{5.05F, 0.1F, -1.0F, 0.3F});
  before = after;
  (void)run_one(*p, one, ++id);
  after = p->counts();
  EXPECT_EQ(after.points_kept - before.points_kept, cap);

  // Empty.
  before = after;
  (void)run_one(*p, {}, ++id);
  after = p->counts();
  EXPECT_EQ(after.points_in - before.points_in, 0U);
  EXPECT_EQ(after.frames_empty - before.frames_empty, 1U);

  // Coordinates of 1e30 (either sign): finite, so out of range.
  std::vector<geometry::Point> far(500);
  for (std::size_t i = 0; i < far.size(); ++i) {
    const float s = i % 2 == 0 ? 1e30F : -1e30F;
    far[i] = {s, -s, i % 3 == 0 ? s : 0.0F, 1.0F};
  }
  before = after;
  (void)run_one(*p, far, ++id);
  after = p->counts();
  EXPECT_EQ(after.base.points_out_of_range - before.base.points_out_of_range, 500U);

  // Every hostile frame was processed, none failed, and the pipeline is still exact.
  EXPECT_EQ(after.base.frames_processed, id);
  EXPECT_EQ(after.frames_network_failed, 0U);
  const std::vector<geometry::Point> normal = synthetic_frame(99, 900);
  ++id;
  expect_same(run_one(*p, normal, id), ref.run(normal), id);
}

TEST_F(PipelineTest, PlanHoldsEveryBufferOnceAndTheWeightsStayMapped) {
  const std::unique_ptr<Pipeline> p = make();
  ASSERT_TRUE(p);
  const MemoryPlan& plan = p->arena().plan();
  for (const char* name :
       {"pillars.features", "pillars.cell_to_pillar", "graph.workspace", "decode.boxes",
        "decode.detections", "frames.items", "detections.items"}) {
    EXPECT_NE(plan.find(name), nullptr) << name;
  }
  const Region* ws = plan.find("graph.workspace");
  ASSERT_NE(ws, nullptr);
  EXPECT_EQ(ws->bytes, p->graph_plan().total_floats() * sizeof(float));
  const Region* items = plan.find("frames.items");
  ASSERT_NE(items, nullptr);
  EXPECT_GE(items->bytes, 3 * 2048 * sizeof(geometry::Point));  // 3 mailbox slots
  EXPECT_EQ(p->arena().size(), plan.total_bytes());
  const std::string text = p->format_plan();
  EXPECT_NE(text.find("graph.workspace"), std::string::npos);
  EXPECT_NE(text.find("memory-mapped weights file"), std::string::npos);
  EXPECT_NE(text.find("not in the arena"), std::string::npos);
}

TEST_F(PipelineTest, MaxPointsOverridesTheModelCapacity) {
  PipelineConfig pc;
  pc.max_points = 100;
  const std::unique_ptr<Pipeline> p = make(pc);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->model_config().capacity.max_points, 100);
  (void)run_one(*p, synthetic_frame(3, 250), 1);
  EXPECT_EQ(p->counts().base.points_over_capacity, 150U);
}

TEST_F(PipelineTest, DeepFrameQueueGetsTheSlotsItNeeds) {
  PipelineConfig pc;
  pc.frame_queue_depth = 4;
  const std::unique_ptr<Pipeline> p = make(pc);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->arena().plan().find("frames.headers")->bytes, 7 * sizeof(SlotHeader));
  const std::vector<geometry::Point> points = synthetic_frame(8, 500);
  for (std::uint64_t f = 0; f < 6; ++f) {  // 6 into a queue of 4: the 2 oldest dropped
    ASSERT_EQ(p->submit_points(points, f), Status::ok);
  }
  ASSERT_EQ(p->process_one(), Status::ok);  // the newest; the 3 others superseded
  DetectionSlot slot;
  ASSERT_EQ(p->take_detections(slot), Status::ok);
  EXPECT_EQ(slot.header().id, 5U);
  ASSERT_EQ(p->release_detections(slot), Status::ok);
  const PipelineCounts c = p->counts();
  EXPECT_EQ(c.base.frames.dropped_queue_full, 2U);
  EXPECT_EQ(c.base.frames.dropped_superseded, 3U);
  EXPECT_EQ(p->process_one(), Status::empty);
}

TEST_F(PipelineTest, BadConfigurationsAreRefusedWithAMessage) {
  PipelineConfig pc;
  pc.frame_queue_depth = 4;
  pc.frame_slots = 3;  // a deep queue needs depth + 3
  std::unique_ptr<Pipeline> p;
  StartError e = Pipeline::create(load(), pc, p);
  EXPECT_EQ(e.status, Status::invalid_argument);
  EXPECT_NE(e.message.find("frame pool"), std::string::npos) << e.message;
  EXPECT_FALSE(p);

  pc = {};
  pc.max_points = -1;
  e = Pipeline::create(load(), pc, p);
  EXPECT_EQ(e.status, Status::invalid_argument);
  EXPECT_FALSE(p);

  pc = {};
  pc.output.min_score = -0.5F;
  e = Pipeline::create(load(), pc, p);
  EXPECT_EQ(e.status, Status::invalid_argument);
  EXPECT_NE(e.message.find("output: min score"), std::string::npos) << e.message;
  EXPECT_FALSE(p);

  // A lookup without the tensors: the binding names one.
  const detectors::Config c = tiny_config();
  e = Pipeline::create(
      c, detectors::build_graph(c), [](std::string_view) { return std::span<const float>{}; }, {},
      p);
  EXPECT_EQ(e.status, Status::invalid_argument);
  EXPECT_NE(e.message.find("weights"), std::string::npos) << e.message;
  EXPECT_FALSE(p);
}

TEST_F(PipelineTest, WorkerThreadMatchesInferenceFrameByFrame) {
  MIXSUP_REQUIRE_THREADS();
  const std::unique_ptr<Pipeline> p = make();
  ASSERT_TRUE(p);
  Reference ref;
  ASSERT_TRUE(p->start().ok());
  EXPECT_EQ(p->process_one(), Status::invalid_argument);  // the worker is the consumer now
  EXPECT_FALSE(p->start().ok());
  constexpr std::uint64_t kFrames = 40;
  std::vector<std::vector<geometry::Point>> frames;
  for (std::uint64_t f = 0; f < kFrames; ++f) {
    frames.push_back(synthetic_frame(500 + f, 400 + 37 * f));
  }
  std::uint64_t compared = 0;
  for (std::uint64_t f = 0; f < kFrames; ++f) {
    while (p->submit_points(frames[f], f) != Status::ok) {
      std::this_thread::yield();
    }
    DetectionSlot slot;
    while (p->take_detections(slot) != Status::ok) {
      std::this_thread::yield();
    }
    ASSERT_EQ(slot.header().id, f);
    expect_same(slot.items(), ref.run(frames[f]), f);
    ++compared;
    ASSERT_EQ(p->release_detections(slot), Status::ok);
  }
  p->stop();
  EXPECT_FALSE(p->running());
  EXPECT_EQ(compared, kFrames);
  EXPECT_EQ(p->counts().base.frames_processed, kFrames);
  EXPECT_EQ(p->process_one(), Status::empty);  // the host may process again after stop()
}

TEST_F(PipelineTest, WorkerUnderABurstDropsOldFramesAndAccountsForAll) {
  MIXSUP_REQUIRE_THREADS();
  const std::unique_ptr<Pipeline> p = make();
  ASSERT_TRUE(p);
  const std::vector<geometry::Point> points = synthetic_frame(5, 1500);
  ASSERT_TRUE(p->start().ok());
  std::uint64_t submitted = 0;
  for (std::uint64_t f = 0; f < 300; ++f) {
    if (p->submit_points(points, f) == Status::ok) {
      ++submitted;
    }
    DetectionSlot slot;
    while (p->take_detections(slot) == Status::ok) {
      (void)p->release_detections(slot);
    }
  }
  while (p->stats().frames_processed.value() == 0) {
    std::this_thread::yield();
  }
  p->stop();
  const PipelineCounts c = p->counts();
  EXPECT_EQ(c.base.frames.submitted, submitted);
  EXPECT_GT(c.base.frames.dropped(), 0U);  // 300 back-to-back frames: latest wins
  // Processed, replaced by a newer one, or the last one still waiting in the mailbox.
  EXPECT_LE(c.base.frames.submitted - c.base.frames.taken - c.base.frames.dropped(), 1U);
  EXPECT_EQ(c.base.frames.taken, c.base.frames_processed);
  EXPECT_GT(c.base.frames_processed, 0U);
}

TEST_F(PipelineTest, CorruptWeightsFileIsRefusedByTheLoader) {
  const std::filesystem::path bad = path_->string() + ".bad";
  std::filesystem::copy_file(*path_, bad, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(bad, std::filesystem::file_size(bad) / 2);
  model::FrozenDetector m;
  const weights::Error e = model::load_frozen_detector(bad, m);
  EXPECT_FALSE(e.ok());
  EXPECT_NE(e.message().find(bad.string()), std::string::npos) << e.message();
  std::filesystem::remove(bad);
}

}  // namespace
}  // namespace mixsup::runtime
