#include "mixsup/train/loop/train_loop.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/inference.hpp"
#include "mixsup/eval/evaluate.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/sim/sensor.hpp"
#include "mixsup/testing/thread_exchange.hpp"
#include "mixsup/testing/threads.hpp"
#include "mixsup/train/error.hpp"
#include "mixsup/train/loop/training_data.hpp"

namespace mixsup::train {
namespace {

namespace fs = std::filesystem;

// A detector small enough to train in seconds: 25.6 m x 25.6 m ahead, 80 x 80 pillars.
detectors::Config tiny_model() {
  detectors::Config c;
  c.grid = {.x_min = 0.0F,
            .x_max = 25.6F,
            .y_min = -12.8F,
            .y_max = 12.8F,
            .z_min = -3.0F,
            .z_max = 1.0F,
            .pillar = 0.32F};
  c.capacity = {.max_points = 150'000, .max_pillars = 6'400};
  c.backbone.pfn_channels = 16;
  c.backbone.channels = {16, 32, 32};
  c.backbone.convs = {1, 1, 1};
  c.backbone.up_channels = 16;
  c.backbone.head_channels = 32;
  c.backbone.bn_momentum = 0.1F;
  return c;
}

struct Data {
  std::vector<io::Frame> frames;
  labels::LabelSet set;
  TrainingData training;
};

const Data& data() {
  static const Data d = [] {
    Data out;
    for (std::uint64_t s = 0; s < 4; ++s) {
      out.frames.push_back(
          sim::simulate_frame(sim::preset("default"), {}, 100 + s, "00000" + std::to_string(s)));
    }
    labels::LabelConfig lc;
    lc.mode = labels::BudgetMode::all_boxes;
    out.set = labels::make_label_set(out.frames, lc);
    out.training = make_training_data(out.frames, out.set);
    return out;
  }();
  return d;
}

fs::path fresh_dir(const std::string& name) {
  // The pid keeps two builds' runs (worktrees, CI beside a developer) out of each other's way.
  const fs::path p =
      fs::temp_directory_path() / ("mixsup_train_loop_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

TrainOptions options(const fs::path& out) {
  TrainOptions o;
  o.model = tiny_model();
  o.epochs = 2;
  o.batch_size = 2;
  o.replicas = 2;
  o.threads = mixsup::testing::usable_threads();  // the numbers do not depend on it
  o.out_dir = out;
  o.checkpoint_every = 100;
  o.seed = 5;
  return o;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(TrainingData, LeavesOutFramesThatWereNeverAnnotated) {
  const Data& d = data();
  labels::LabelConfig lc;
  lc.mode = labels::BudgetMode::frame_share;
  lc.share = 0.5;
  lc.seed = 3;
  const labels::LabelSet set = labels::make_label_set(d.frames, lc);
  std::size_t chosen = 0;
  for (const labels::FrameLabels& f : set.frames) {
    chosen += f.boxes.empty() ? 0 : 1;
  }
  ASSERT_GT(chosen, 0U);
  ASSERT_LT(chosen, d.frames.size());  // the control: some frames hold objects but no label
  const TrainingData t = make_training_data(d.frames, set);
  EXPECT_EQ(t.samples.size(), chosen);
  EXPECT_EQ(t.unannotated_frames, d.frames.size() - chosen);
  for (const Sample& s : t.samples) {
    EXPECT_FALSE(s.boxes.empty());
  }
  // Every frame of a full-box set is annotated: nothing is left out.
  EXPECT_EQ(d.training.samples.size(), d.frames.size());
  EXPECT_EQ(d.training.unannotated_frames, 0U);
}

TEST(TrainLoop, StoppedAndResumedRunEqualsAStraightRun) {
  const fs::path straight = fresh_dir("straight");
  const TrainResult a = train_detector(options(straight), data().training);
  ASSERT_TRUE(a.finished);
  EXPECT_EQ(a.steps, 4);  // 4 frames / batch 2 x 2 epochs

  const fs::path split = fresh_dir("split");
  TrainOptions first = options(split);
  first.stop_after_steps = 3;  // mid-epoch: the resumed run must rebuild the epoch's order
  const TrainResult b1 = train_detector(first, data().training);
  EXPECT_FALSE(b1.finished);
  EXPECT_EQ(b1.steps, 3);
  const TrainResult b2 = train_detector(options(split), data().training);
  EXPECT_TRUE(b2.resumed);
  ASSERT_TRUE(b2.finished);
  EXPECT_EQ(b2.last_loss, a.last_loss);
  EXPECT_EQ(bytes(a.weights), bytes(b2.weights)) << "weights differ after resume";
}

// Trains with each rank of a ThreadGroup on its own thread; the first exception, if any.
std::exception_ptr train_on_ranks(int ranks, const std::function<TrainOptions(int)>& make) {
  testing::ThreadGroup group(ranks);
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranks));
  std::vector<std::thread> threads;
  for (int r = 0; r < ranks; ++r) {
    threads.emplace_back([&, r] {
      try {
        TrainOptions o = make(r);
        o.exchange = &group.rank(r);
        (void)train_detector(o, data().training);
      } catch (...) {
        errors[static_cast<std::size_t>(r)] = std::current_exception();
        group.give_up();
      }
    });
  }
  for (std::thread& t : threads) {
    t.join();
  }
  for (const std::exception_ptr& e : errors) {
    if (e) {
      return e;
    }
  }
  return nullptr;
}

// Without MPI (the sanitizer and cross builds may have none): the cli.mpi_* tests run the same
// through mpirun.
TEST(TrainLoop, RanksWriteTheFilesOfOneProcessWithTheSameReplicas) {
  MIXSUP_REQUIRE_THREADS();
  for (const int replicas : {2, 4}) {
    const auto with = [&](const fs::path& out) {
      TrainOptions o = options(out);
      o.replicas = replicas;
      o.batch_size = replicas;
      o.epochs = 2;
      o.threads = 1;
      return o;
    };
    const fs::path one = fresh_dir("one_" + std::to_string(replicas));
    ASSERT_TRUE(train_detector(with(one), data().training).finished);
    for (const int ranks : {2, 4}) {
      if (ranks > replicas) {
        continue;
      }
      const fs::path split = fresh_dir("ranks_" + std::to_string(ranks));
      const std::exception_ptr e = train_on_ranks(ranks, [&](int) { return with(split); });
      ASSERT_FALSE(e) << ranks << " ranks threw";
      for (const char* f : {"checkpoint.bin", "train_log.tsv", "weights.mixsupw"}) {
        EXPECT_EQ(bytes(one / f), bytes(split / f))
            << f << " of " << ranks << " ranks differs from one process, " << replicas
            << " replicas";
      }
    }
  }
}

TEST(TrainLoop, RanksRefuseOptionsThatDifferBetweenThem) {
  MIXSUP_REQUIRE_THREADS();
  const fs::path out = fresh_dir("ranks_differ");
  const std::exception_ptr e = train_on_ranks(2, [&](int rank) {
    TrainOptions o = options(out);
    o.max_lr = rank == 0 ? 1e-3 : 2e-3;
    return o;
  });
  ASSERT_TRUE(e);
  try {
    std::rethrow_exception(e);
  } catch (const TrainError& t) {
    EXPECT_NE(std::string(t.what()).find("differs between ranks"), std::string::npos) << t.what();
  }
  EXPECT_FALSE(fs::exists(out / "checkpoint.bin"));
}

TEST(TrainLoop, RefusesACheckpointOfOtherOptions) {
  const fs::path out = fresh_dir("other");
  TrainOptions o = options(out);
  o.stop_after_steps = 1;
  (void)train_detector(o, data().training);
  o.max_lr *= 2.0;
  EXPECT_THROW((void)train_detector(o, data().training), TrainError);
}

TEST(TrainLoop, RefusesBadOptions) {
  TrainOptions o = options(fresh_dir("bad"));
  o.batch_size = 3;  // not a multiple of 2 replicas
  EXPECT_THROW((void)train_detector(o, data().training), TrainError);
  o = options(fresh_dir("bad"));
  o.batch_size = 8;  // more than the 4 frames
  EXPECT_THROW((void)train_detector(o, data().training), TrainError);
}

// Marks ground truth outside the detector's grid as unknown (ignored by the evaluator): the
// simulated world is 360 degrees, the detector sees the grid only.
std::vector<io::Frame> ground_truth_in_grid(const detectors::Config& c) {
  std::vector<io::Frame> gt = data().frames;
  for (io::Frame& f : gt) {
    f.points.clear();
    for (io::Object& o : f.objects) {
      if (!(o.box.x >= c.grid.x_min && o.box.x < c.grid.x_max && o.box.y >= c.grid.y_min &&
            o.box.y < c.grid.y_max)) {
        o.difficulty = io::Difficulty::unknown;
      }
    }
  }
  return gt;
}

struct CarAp {
  std::size_t num_gt = 0;
  double ap_r40 = 0.0;
};

// The BEV AP (IoU 0.5) of the exported model's cars on the training frames.
CarAp car_ap_on_the_training_frames(const TrainOptions& o, const TrainResult& r) {
  model::FrozenDetector model;
  const weights::Error e = model::load_frozen_detector(r.weights, model);
  EXPECT_TRUE(e.ok()) << e.message();
  EXPECT_EQ(model.config.architecture, o.model.architecture);
  detectors::Inference inference(model.config, model.graph);
  EXPECT_EQ(inference.bind([&](std::string_view n) {
    const weights::TensorInfo* t = model.file.find(n);
    return t == nullptr ? std::span<const float>{} : t->floats();
  }),
            nn::Status::ok);
  detectors::InferenceStorage storage(inference);
  std::vector<std::vector<io::Object>> predictions;
  for (const io::Frame& f : data().frames) {
    const detectors::InferenceResult res = inference.run(f.points, storage.buffers());
    EXPECT_EQ(res.status, nn::Status::ok);
    auto& p = predictions.emplace_back();
    for (const detectors::Detection& d : res.detections) {
      io::Object obj;
      obj.type = io::object_type(static_cast<io::ObjectClass>(d.cls));
      obj.box = d.box;
      obj.score = d.score;
      p.push_back(obj);
    }
  }
  const std::vector<io::Frame> gt = ground_truth_in_grid(o.model);
  eval::EvalConfig config = eval::EvalConfig::synthetic();
  config.iou = eval::loose_thresholds();
  // KITTI's AP needs over 40 ground-truth objects: below that, its 41 recall positions outnumber
  // the thresholds and a perfect curve scores (num_gt - 1) / 40. The frames count as many times
  // over (with their own predictions) as that takes, which leaves precision and recall as they
  // are. How many cars the grid holds depends on the platform's libm (the simulator's frames).
  const auto evaluate = [&](int copies) {
    std::vector<eval::FrameObjects> frames;
    for (int copy = 0; copy < copies; ++copy) {
      for (std::size_t i = 0; i < gt.size(); ++i) {
        frames.push_back({gt[i].objects, predictions[i]});
      }
    }
    return eval::evaluate(frames, config);
  };
  const std::size_t cars = evaluate(1)
                               .of(io::ObjectClass::car)
                               .curve(eval::Metric::bev, io::Difficulty::moderate)
                               .num_gt;
  EXPECT_GE(cars, 4U) << "too few cars in the grid to say anything";
  const eval::EvalResult result =
      evaluate(static_cast<int>(41 / std::max<std::size_t>(cars, 1) + 1));
  const eval::Curve& car =
      result.of(io::ObjectClass::car).curve(eval::Metric::bev, io::Difficulty::moderate);
  EXPECT_GT(car.num_gt, 41U);
  return {car.num_gt, car.ap_r40};
}

TEST(TrainLoop, OverfitsAFewFramesToAHighAp) {
  const fs::path out = fresh_dir("overfit");
  TrainOptions o = options(out);
  o.epochs = 40;
  o.augmentation = false;
  o.max_lr = 1e-2;
  o.checkpoint_every = 1000;
  const TrainResult r = train_detector(o, data().training);
  ASSERT_TRUE(r.finished);
  const CarAp car = car_ap_on_the_training_frames(o, r);
  EXPECT_GT(car.ap_r40, 80.0) << "the detector did not fit " << car.num_gt << " cars";
  std::printf("overfit: %zu cars, BEV AP R40 (IoU 0.5) %.1f, loss %.4f\n", car.num_gt, car.ap_r40,
              r.last_loss);
}

detectors::Config tiny_anchor_model() {
  detectors::Config c = tiny_model();
  c.architecture = detectors::Architecture::anchor_pillar;
  c.backbone.direction_bins = 2;
  return c;
}

TEST(TrainLoop, AnchorPillarOverfitsAFewFramesToAHighAp) {
  const fs::path out = fresh_dir("overfit_anchor");
  TrainOptions o = options(out);
  o.model = tiny_anchor_model();
  o.epochs = 40;
  o.augmentation = false;
  o.max_lr = 1e-2;
  o.checkpoint_every = 1000;
  const TrainResult r = train_detector(o, data().training);
  ASSERT_TRUE(r.finished);
  const CarAp car = car_ap_on_the_training_frames(o, r);
  EXPECT_GT(car.ap_r40, 80.0) << "the anchor detector did not fit " << car.num_gt << " cars";
  std::printf("overfit anchor-pillar: %zu cars, BEV AP R40 (IoU 0.5) %.1f, loss %.4f\n", car.num_gt,
              car.ap_r40, r.last_loss);
}

// The two-stage model: the first stage as above, then the second on its proposals. The refined
// detections must still fit the frames, and the second stage's loss must fall.
TEST(TrainLoop, TwoStageOverfitsAFewFramesAndItsSecondStageLearns) {
  const fs::path out = fresh_dir("overfit_two_stage");
  TrainOptions o = options(out);
  o.model.refine.enabled = true;
  o.model.refine.proposals = 32;
  o.model.refine.hidden = 32;
  o.model.refine.point_channels = 16;
  o.epochs = 40;
  o.refine.epochs = 30;
  o.augmentation = false;
  o.max_lr = 1e-2;
  o.checkpoint_every = 1000;
  o.log_every = 1;
  std::vector<double> second;
  const TrainResult r = train_detector(o, data().training, [&](const StepReport& s) {
    if (s.stage == 2) {
      second.push_back(s.loss);
    }
  });
  ASSERT_TRUE(r.finished);
  ASSERT_GE(second.size(), 10U);
  const auto mean = [](auto first, auto last) {
    double sum = 0.0;
    for (auto it = first; it != last; ++it) {
      sum += *it;
    }
    return sum / static_cast<double>(last - first);
  };
  const double early = mean(second.begin(), second.begin() + 5);
  const double late = mean(second.end() - 5, second.end());
  EXPECT_LT(late, 0.8 * early) << "the second stage's loss did not fall";
  const CarAp car = car_ap_on_the_training_frames(o, r);
  EXPECT_GT(car.ap_r40, 80.0) << "the two-stage detector did not fit " << car.num_gt << " cars";
  std::printf(
      "overfit two-stage: %zu cars, BEV AP R40 (IoU 0.5) %.1f, second-stage loss %.4f -> "
      "%.4f\n",
      car.num_gt, car.ap_r40, early, late);
}

TEST(TrainLoop, AnchorPillarRunsHaveTheirOwnFingerprintAndCenterpointsKeepTheirs) {
  TrainOptions o = options(fresh_dir("fingerprint"));
  const std::string centre = options_fingerprint(o);
  EXPECT_EQ(centre.find("anchor"), std::string::npos) << "old runs must resume unchanged";
  o.model = tiny_anchor_model();
  const std::string anchor = options_fingerprint(o);
  EXPECT_NE(anchor.find("anchor_loss"), std::string::npos);
  EXPECT_NE(anchor.find("anchor-pillar"), std::string::npos);
  o.anchor_loss.gamma = 1.0;
  EXPECT_NE(options_fingerprint(o), anchor);
  o.anchor_loss.alpha = 1.5;
  EXPECT_THROW((void)train_detector(o, data().training), TrainError);
}

TEST(TrainLoop, AnchorPillarTrainsOnMixedLabelsAndExportsAnAnchorWeightsFile) {
  const fs::path out = fresh_dir("anchor_short");
  TrainOptions o = options(out);
  o.model = tiny_anchor_model();
  o.epochs = 3;
  o.checkpoint_every = 1000;
  labels::LabelConfig lc;  // MixSup: a few boxes, the rest clusters
  lc.mode = labels::BudgetMode::box_share;
  lc.share = 0.2;
  const labels::LabelSet set = labels::make_label_set(data().frames, lc);
  const TrainingData mixed = make_training_data(data().frames, set);
  ASSERT_GT(mixed.cluster_labels, 0U);
  ASSERT_GT(mixed.box_labels, 0U);
  const TrainResult r = train_detector(o, mixed);
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.steps, 6);
  model::FrozenDetector model;
  ASSERT_TRUE(model::load_frozen_detector(r.weights, model).ok());
  EXPECT_EQ(model.file.architecture(), "anchor-pillar");
  EXPECT_TRUE(std::isfinite(r.last_loss));
}

}  // namespace
}  // namespace mixsup::train
