#include "mixsup/eval/evaluate.hpp"

#include <cmath>
#include <span>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/geometry/iou.hpp"

#include "scenes.hpp"

namespace mixsup::eval {
namespace {

using io::Difficulty;
using io::ObjectClass;
using io::ObjectType;
using testing::detection;
using testing::grid;
using testing::object;
using testing::Scene;

constexpr double kTol = 1e-9;

EvalResult run(const Scene& s, const EvalConfig& config = EvalConfig::synthetic()) {
  return evaluate(std::span<const std::vector<io::Object>>(s.gt),
                  std::span<const std::vector<io::Object>>(s.det), config);
}

// A copy, so that it outlives a temporary result.
Curve curve(const EvalResult& r, ObjectClass cls, Metric m = Metric::box3d,
            Difficulty d = Difficulty::moderate) {
  return r.of(cls).curve(m, d);
}

// A scene of all three classes, 41 or more objects each.
Scene three_classes(std::size_t n) {
  Scene s = grid(ObjectType::car, n);
  const Scene p = grid(ObjectType::pedestrian, n);
  const Scene c = grid(ObjectType::cyclist, n);
  for (std::size_t f = 0; f < s.gt.size(); ++f) {
    for (const Scene* other : {&p, &c}) {
      for (std::size_t k = 0; k < other->gt[f].size(); ++k) {
        io::Object g = other->gt[f][k];
        io::Object d = other->det[f][k];
        // Side by side with the cars, not on them.
        const float dy = other == &p ? 5.0F : -5.0F;
        g.box.y += dy;
        d.box.y += dy;
        s.gt[f].push_back(g);
        s.det[f].push_back(d);
      }
    }
  }
  return s;
}

TEST(EvaluateTest, PerfectPredictionsScore100) {
  const Scene s = three_classes(45);
  for (const EvalConfig& cfg : {EvalConfig::synthetic(), EvalConfig::kitti()}) {
    const EvalResult r = run(s, cfg);
    EXPECT_EQ(r.num_frames, 4U);
    EXPECT_EQ(r.num_predictions, 135U);
    for (const ObjectClass cls :
         {ObjectClass::car, ObjectClass::pedestrian, ObjectClass::cyclist}) {
      for (const Metric m : {Metric::box3d, Metric::bev}) {
        for (const Difficulty d : kLevels) {
          const Curve c = curve(r, cls, m, d);
          EXPECT_EQ(c.num_gt, 45U);
          EXPECT_EQ(c.thresholds.size(), 41U);
          EXPECT_NEAR(c.ap_r40, 100.0, kTol) << io::name(cls) << " " << name(m);
          EXPECT_NEAR(c.ap_r11, 100.0, kTol);
          EXPECT_EQ(c.counts.back().tp, 45U);
          EXPECT_EQ(c.counts.back().fp, 0U);
          EXPECT_EQ(c.counts.back().fn, 0U);
        }
      }
    }
    EXPECT_NEAR(r.mean_ap(Metric::box3d, Difficulty::moderate, Interpolation::r40).value(), 100.0,
                kTol);
  }
}

TEST(EvaluateTest, FortyObjectsCannotReach100) {
  // The devkit's recall samples stand for i/40 only with 41 or more objects: 40 perfect
  // detections give 40 thresholds, samples 0..39 at precision 1 and sample 40 at 0.
  const EvalResult r = run(grid(ObjectType::car, 40));
  const Curve c = curve(r, ObjectClass::car);
  EXPECT_EQ(c.thresholds.size(), 40U);
  EXPECT_NEAR(c.ap_r40, 39.0 / 40.0 * 100.0, kTol);
  EXPECT_NEAR(c.ap_r11, 10.0 / 11.0 * 100.0, kTol);
}

TEST(EvaluateTest, AMissedObjectLowersRecall) {
  // 41 cars, the lowest-scored one missed: 40 true positives over 41 ground truth. Each adds
  // 1/41 recall, more than a 1/40 step, so all 40 scores are thresholds (samples 0..39 at
  // precision 1, sample 40 at 0): R40 = 39/40, R11 = 10/11.
  Scene s = grid(ObjectType::car, 41);
  ASSERT_EQ(s.det[0].size(), 11U);
  s.det[0].pop_back();  // object 40, the last and lowest scored
  const Curve c = curve(run(s), ObjectClass::car);
  EXPECT_EQ(c.num_gt, 41U);
  EXPECT_EQ(c.thresholds.size(), 40U);
  EXPECT_EQ(c.counts.back().tp, 40U);
  EXPECT_EQ(c.counts.back().fn, 1U);
  EXPECT_NEAR(c.recall.back(), 40.0 / 41.0, kTol);
  EXPECT_NEAR(c.ap_r40, 97.5, kTol);
  EXPECT_NEAR(c.ap_r11, 1000.0 / 11.0, kTol);

  // Half of 82 missed: 41 true positives at recall steps of 1/82, about half a sample. The
  // devkit keeps a score when its recall is at least as near the sought sample (k/40) as the
  // next score's: the TPs number 1, 2, 4, 6, ..., 20, then (the 1/82 vs 1/80 drift) 23, 25,
  // ..., 41: 21 thresholds, samples 0..20 at precision 1. R40 = 20/40, R11 = 6/11.
  Scene h = grid(ObjectType::car, 82);
  for (auto& frame : h.det) {
    std::erase_if(frame, [](const io::Object& o) { return o.score < 0.505F; });  // k < 41
  }
  const Curve hc = curve(run(h), ObjectClass::car);
  EXPECT_EQ(hc.num_gt, 82U);
  EXPECT_EQ(hc.counts.back().tp, 41U);
  EXPECT_EQ(hc.thresholds.size(), 21U);
  EXPECT_NEAR(hc.ap_r40, 50.0, kTol);
  EXPECT_NEAR(hc.ap_r11, 6.0 / 11.0 * 100.0, kTol);
}

TEST(EvaluateTest, AFalsePositiveAboveEveryTruePositive) {
  // At the k-th threshold k + 1 true positives and the false positive: precision
  // (k + 1) / (k + 2), rising with k, so the envelope is 41/42 everywhere.
  Scene s = grid(ObjectType::car, 41);
  io::Object fp = detection(object(ObjectType::car, 5.0F, -20.0F), 0.99F);
  s.det[1].push_back(fp);
  const Curve c = curve(run(s), ObjectClass::car);
  ASSERT_EQ(c.thresholds.size(), 41U);
  EXPECT_EQ(c.counts.front().tp, 1U);
  EXPECT_EQ(c.counts.front().fp, 1U);
  EXPECT_EQ(c.counts.back().fp, 1U);
  for (const double p : c.precision) {
    EXPECT_NEAR(p, 41.0 / 42.0, kTol);
  }
  EXPECT_NEAR(c.ap_r40, 4100.0 / 42.0, kTol);
  EXPECT_NEAR(c.ap_r11, 4100.0 / 42.0, kTol);

  // The same false positive below every true positive changes nothing: the curve stops at
  // the last true positive's score.
  s.det[1].back().score = 0.01F;
  EXPECT_NEAR(curve(run(s), ObjectClass::car).ap_r40, 100.0, kTol);
}

// Shifts each detection along its heading so that its 3-D IoU with its box is `iou`.
Scene shifted(ObjectType type, double iou) {
  Scene s = grid(type, 41);
  const bool car = type == ObjectType::car;
  const double l = car ? 4.0 : 0.8;
  // Same w, h and yaw: IoU = (l - d) / (l + d).
  const double d = l * (1.0 - iou) / (1.0 + iou);
  for (auto& frame : s.det) {
    for (io::Object& o : frame) {
      o.box.x += static_cast<float>(d * std::cos(0.3));
      o.box.y += static_cast<float>(d * std::sin(0.3));
    }
  }
  return s;
}

TEST(EvaluateTest, IouJustUnderAndJustOverTheThreshold) {
  for (const auto& [type, cls, threshold] :
       {std::tuple{ObjectType::car, ObjectClass::car, 0.7},
        std::tuple{ObjectType::pedestrian, ObjectClass::pedestrian, 0.5}}) {
    const Scene under = shifted(type, threshold - 0.005);
    const Scene over = shifted(type, threshold + 0.005);
    const double iou_under = geometry::iou_3d(under.gt[0][0].box, under.det[0][0].box);
    const double iou_over = geometry::iou_3d(over.gt[0][0].box, over.det[0][0].box);
    ASSERT_NEAR(iou_under, threshold - 0.005, 1e-4);
    ASSERT_NEAR(iou_over, threshold + 0.005, 1e-4);
    for (const Metric m : {Metric::box3d, Metric::bev}) {
      EXPECT_NEAR(curve(run(over), cls, m).ap_r40, 100.0, kTol) << io::name(cls) << name(m);
      const Curve u = curve(run(under), cls, m);
      EXPECT_EQ(u.num_gt, 41U);
      EXPECT_TRUE(u.thresholds.empty());
      EXPECT_EQ(u.ap_r40, 0.0);
      EXPECT_EQ(u.ap_r11, 0.0);
    }
    // The loose set (Car 0.5, Pedestrian 0.25) accepts the near miss.
    EvalConfig loose = EvalConfig::synthetic();
    loose.iou = loose_thresholds();
    EXPECT_NEAR(curve(run(under, loose), cls).ap_r40, 100.0, kTol);
  }
}

TEST(EvaluateTest, BevIgnoresHeightAnd3dDoesNot) {
  // Lifted by 0.6 of 1.5 m: BEV IoU 1, 3-D IoU 0.9 / 2.1 = 0.43.
  Scene s = grid(ObjectType::car, 41);
  for (auto& frame : s.det) {
    for (io::Object& o : frame) {
      o.box.z += 0.6F;
    }
  }
  const EvalResult r = run(s);
  EXPECT_NEAR(curve(r, ObjectClass::car, Metric::bev).ap_r40, 100.0, kTol);
  EXPECT_EQ(curve(r, ObjectClass::car, Metric::box3d).ap_r40, 0.0);
}

TEST(EvaluateTest, RotationCounts) {
  // Turned by 90 degrees about its centre: a 4 x 2 car overlaps its box in a 2 x 2 square,
  // BEV IoU 4 / 12.
  Scene s = grid(ObjectType::car, 41);
  for (auto& frame : s.det) {
    for (io::Object& o : frame) {
      o.box.yaw += 1.5707963F;
    }
  }
  ASSERT_NEAR(geometry::iou_bev(s.gt[0][0].box, s.det[0][0].box), 1.0 / 3.0, 1e-4);
  EXPECT_EQ(curve(run(s), ObjectClass::car, Metric::bev).ap_r40, 0.0);
}

TEST(EvaluateTest, ADetectionInsideDontCareIsIgnored) {
  Scene s = grid(ObjectType::car, 41);
  io::Object dc;
  dc.type = ObjectType::dont_care;
  dc.bbox2d = {600.0F, 150.0F, 700.0F, 250.0F};
  s.gt[2].push_back(dc);
  // A false positive in 3-D whose 2-D box lies 80 % inside the region (above Car's 0.7).
  io::Object fp = detection(object(ObjectType::car, 5.0F, -20.0F), 0.99F);
  fp.bbox2d = {620.0F, 160.0F, 720.0F, 240.0F};
  s.det[2].push_back(fp);
  EvalConfig cfg = EvalConfig::synthetic();
  EXPECT_NEAR(curve(run(s, cfg), ObjectClass::car).ap_r40, 100.0, kTol);
  EXPECT_EQ(curve(run(s, cfg), ObjectClass::car).counts.front().fp, 0U);
  // The devkit's BEV/3-D behaviour: DontCare regions do not excuse anything.
  cfg.dont_care = DontCareRule::none;
  EXPECT_NEAR(curve(run(s, cfg), ObjectClass::car).ap_r40, 4100.0 / 42.0, kTol);
  // 60 % inside is not enough for a car (0.7), but is for a pedestrian (0.5).
  fp.bbox2d = {640.0F, 160.0F, 740.0F, 240.0F};
  s.det[2].back() = fp;
  EXPECT_NEAR(curve(run(s), ObjectClass::car).ap_r40, 4100.0 / 42.0, kTol);
  Scene p = grid(ObjectType::pedestrian, 41);
  p.gt[2].push_back(dc);
  fp.type = ObjectType::pedestrian;
  p.det[2].push_back(fp);
  EXPECT_NEAR(curve(run(p), ObjectClass::pedestrian).ap_r40, 100.0, kTol);
  // A detection matched to ground truth keeps its match even inside a region.
  p.det[2].pop_back();
  p.gt[2].back().bbox2d = p.det[2][0].bbox2d;
  EXPECT_EQ(curve(run(p), ObjectClass::pedestrian).counts.back().tp, 41U);
}

TEST(EvaluateTest, NeighbouringClassesNeitherCountNorPenalise) {
  for (const auto& [neighbour, cls, base] :
       {std::tuple{ObjectType::van, ObjectClass::car, ObjectType::car},
        std::tuple{ObjectType::person_sitting, ObjectClass::pedestrian, ObjectType::pedestrian}}) {
    Scene s = grid(base, 41);
    const io::Object n = object(neighbour, 5.0F, -20.0F);
    s.gt[3].push_back(n);
    // Detected as the class, with the highest score: neither TP nor FP.
    s.det[3].push_back(detection(n, 0.99F));
    ASSERT_EQ(s.det[3].back().type, base);
    const Curve c = curve(run(s), cls);
    EXPECT_EQ(c.num_gt, 41U);
    EXPECT_EQ(c.num_ignored_gt, 1U);
    EXPECT_EQ(c.counts.front().fp, 0U);
    EXPECT_NEAR(c.ap_r40, 100.0, kTol) << io::name(cls);
    // Missed: no false negative either.
    s.det[3].pop_back();
    EXPECT_EQ(curve(run(s), cls).counts.back().fn, 0U);
  }
  // A truck is not a car's neighbour: a car detection on it is a false positive.
  Scene s = grid(ObjectType::car, 41);
  io::Object truck_as_car = detection(object(ObjectType::truck, 5.0F, -20.0F), 0.99F);
  truck_as_car.type = ObjectType::car;
  s.gt[3].push_back(object(ObjectType::truck, 5.0F, -20.0F));
  s.det[3].push_back(truck_as_car);
  EXPECT_NEAR(curve(run(s), ObjectClass::car).ap_r40, 4100.0 / 42.0, kTol);
}

TEST(EvaluateTest, DetectionsOfAnotherClassAreNotConsidered) {
  // Pedestrian detections on the cars: Car keeps 100 from its own detections, Pedestrian has
  // no ground truth (AP undefined, left out of the mean).
  Scene s = grid(ObjectType::car, 41);
  for (auto& frame : s.det) {
    const std::size_t n = frame.size();
    for (std::size_t k = 0; k < n; ++k) {
      io::Object p = frame[k];
      p.type = ObjectType::pedestrian;
      frame.push_back(p);
    }
  }
  const EvalResult r = run(s);
  EXPECT_NEAR(curve(r, ObjectClass::car).ap_r40, 100.0, kTol);
  EXPECT_FALSE(curve(r, ObjectClass::pedestrian).defined());
  EXPECT_NEAR(r.mean_ap(Metric::box3d, Difficulty::moderate, Interpolation::r40).value(), 100.0,
              kTol);
}

TEST(EvaluateTest, DifficultyLevelsAreCumulative) {
  // 41 Easy cars detected, plus one Hard car: it counts for Hard only.
  Scene s = grid(ObjectType::car, 41);
  const io::Object hard = object(ObjectType::car, 5.0F, -20.0F, Difficulty::hard);
  s.gt[1].push_back(hard);
  s.det[1].push_back(detection(hard, 0.995F));
  EvalResult r = run(s);
  EXPECT_EQ(curve(r, ObjectClass::car, Metric::box3d, Difficulty::easy).num_gt, 41U);
  EXPECT_EQ(curve(r, ObjectClass::car, Metric::box3d, Difficulty::moderate).num_gt, 41U);
  EXPECT_EQ(curve(r, ObjectClass::car, Metric::box3d, Difficulty::hard).num_gt, 42U);
  // Detected: neither TP nor FP at Moderate (ignored ground truth), a TP at Hard.
  const Curve mod = curve(r, ObjectClass::car);
  EXPECT_EQ(mod.counts.front().fp, 0U);
  EXPECT_EQ(mod.counts.back().tp, 41U);
  EXPECT_NEAR(mod.ap_r40, 100.0, kTol);
  EXPECT_EQ(curve(r, ObjectClass::car, Metric::box3d, Difficulty::hard).counts.back().tp, 42U);
  // Missed: Moderate is still perfect; Hard misses 1 of 42. Recall steps of 1/42 against
  // samples of 1/40: the drift skips one score (the 31st TP), so 40 thresholds, R40 = 39/40.
  s.det[1].pop_back();
  r = run(s);
  EXPECT_NEAR(curve(r, ObjectClass::car).ap_r40, 100.0, kTol);
  const Curve h = curve(r, ObjectClass::car, Metric::box3d, Difficulty::hard);
  EXPECT_EQ(h.thresholds.size(), 40U);
  EXPECT_NEAR(h.ap_r40, 97.5, kTol);
  // Unknown difficulty is ignored at every level.
  s.gt[1].back().difficulty = Difficulty::unknown;
  r = run(s);
  EXPECT_NEAR(curve(r, ObjectClass::car, Metric::box3d, Difficulty::hard).ap_r40, 100.0, kTol);
}

TEST(EvaluateTest, KittiDifficultyComesFromTheImageFields) {
  Scene s = grid(ObjectType::car, 41);
  // Given "Easy", but 30 px high and partly occluded: Moderate by KITTI's table.
  io::Object o = object(ObjectType::car, 5.0F, -20.0F, Difficulty::easy);
  o.bbox2d = {500.0F, 100.0F, 560.0F, 130.0F};
  o.occlusion = 1;
  s.gt[0].push_back(o);
  EvalConfig given = EvalConfig::kitti();
  given.difficulty = DifficultySource::given;
  given.detection_min_height = false;
  EvalConfig table = given;
  table.difficulty = DifficultySource::kitti_2d;
  EXPECT_EQ(curve(run(s, given), ObjectClass::car, Metric::box3d, Difficulty::easy).num_gt, 42U);
  EXPECT_EQ(curve(run(s, table), ObjectClass::car, Metric::box3d, Difficulty::easy).num_gt, 41U);
  EXPECT_EQ(curve(run(s, table), ObjectClass::car, Metric::box3d, Difficulty::moderate).num_gt,
            42U);
}

TEST(EvaluateTest, MinHeightRuleIgnoresLowDetections) {
  Scene s = grid(ObjectType::car, 41);
  // A false positive 30 px high: ignored at Easy (min 40 px) when the rule is on, a false
  // positive at Moderate (min 25 px) and whenever the rule is off.
  io::Object fp = detection(object(ObjectType::car, 5.0F, -20.0F), 0.99F);
  fp.bbox2d = {500.0F, 100.0F, 560.0F, 130.0F};
  s.det[0].push_back(fp);
  EvalConfig on = EvalConfig::synthetic();
  on.detection_min_height = true;
  const EvalResult r = run(s, on);
  EXPECT_NEAR(curve(r, ObjectClass::car, Metric::box3d, Difficulty::easy).ap_r40, 100.0, kTol);
  EXPECT_NEAR(curve(r, ObjectClass::car, Metric::box3d, Difficulty::moderate).ap_r40, 4100.0 / 42.0,
              kTol);
  EXPECT_NEAR(curve(run(s), ObjectClass::car, Metric::box3d, Difficulty::easy).ap_r40,
              4100.0 / 42.0, kTol);
  // A detection with no 2-D box (behind the camera) is never scored under the rule: matched
  // to a car it hides that car (neither TP nor FN), as the devkit does.
  Scene b = grid(ObjectType::car, 41);
  b.det[0][0].bbox2d = {0.0F, 0.0F, 0.0F, 0.0F};
  const Curve c = curve(run(b, on), ObjectClass::car);
  EXPECT_EQ(c.counts.back().tp, 40U);
  EXPECT_EQ(c.counts.back().fn, 0U);
}

TEST(EvaluateTest, R11AndR40DifferOnTheSameCurve) {
  // 41 cars, the first 21 (by score) detected: 21 thresholds at precision 1, so R40 counts
  // samples 1..20 (20/40) and R11 samples 0, 4, ..., 20 (6/11).
  Scene s = grid(ObjectType::car, 41);
  for (auto& frame : s.det) {
    std::erase_if(frame, [](const io::Object& o) { return o.score < 0.5F; });  // k <= 20
  }
  const Curve c = curve(run(s), ObjectClass::car);
  ASSERT_EQ(c.counts.back().tp, 21U);
  EXPECT_EQ(c.thresholds.size(), 21U);
  EXPECT_NEAR(c.ap_r40, 50.0, kTol);
  EXPECT_NEAR(c.ap_r11, 600.0 / 11.0, kTol);
}

TEST(EvaluateTest, EachGroundTruthTakesOneDetection) {
  // Every car detected twice: the duplicates are false positives. A duplicate scores just
  // below its original, so at each threshold (an original's score) the duplicates of the
  // higher originals count: k + 1 TP and k FP at the k-th threshold.
  Scene s = grid(ObjectType::car, 41);
  for (auto& frame : s.det) {
    const std::size_t n = frame.size();
    for (std::size_t k = 0; k < n; ++k) {
      io::Object d = frame[k];
      d.score -= 0.001F;
      frame.push_back(d);
    }
  }
  const Curve c = curve(run(s), ObjectClass::car);
  ASSERT_EQ(c.thresholds.size(), 41U);
  double expected = 0.0;
  for (int i = 1; i <= 40; ++i) {
    expected += (i + 1.0) / (2.0 * i + 1.0);  // max over j >= i is at j = i
  }
  EXPECT_NEAR(c.ap_r40, expected / 40.0 * 100.0, 1e-9);
  EXPECT_EQ(c.counts.back().fp, 40U);
}

TEST(EvaluateTest, RejectsBadBoxesAndMismatchedInput) {
  Scene s = grid(ObjectType::car, 4);
  s.det[1][0].box.l = 0.0F;
  EXPECT_THROW((void)run(s), std::invalid_argument);
  s = grid(ObjectType::car, 4);
  s.det[1][0].score = std::nanf("");
  EXPECT_THROW((void)run(s), std::invalid_argument);
  s = grid(ObjectType::car, 4);
  s.det.pop_back();
  EXPECT_THROW((void)run(s), std::invalid_argument);
}

}  // namespace
}  // namespace mixsup::eval
