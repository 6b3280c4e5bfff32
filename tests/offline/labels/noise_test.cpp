#include "mixsup/labels/noise.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "mixsup/labels/error.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/truth.hpp"

#include "frames.hpp"

namespace mixsup::labels {
namespace {

using testing::add_ground;
using testing::add_object;

struct Moments {
  double mean = 0.0;
  double min = 1e300;
  double max = -1e300;
};

template <class F>
Moments moments(ClusterNoise noise, int draws, F field) {
  Rng rng = make_rng(99, Stream::cluster, static_cast<std::uint64_t>(noise));
  Moments m;
  for (int i = 0; i < draws; ++i) {
    const double v = field(draw_perturbation(noise, rng));
    m.mean += v;
    m.min = std::min(m.min, v);
    m.max = std::max(m.max, v);
  }
  m.mean /= draws;
  return m;
}

constexpr int kDraws = 20000;
constexpr double kDeg = std::numbers::pi / 180.0;

TEST(NoiseDrawTest, Noise0EnlargesByUpToTenPercentAndNothingElse) {
  for (std::size_t d = 0; d < 3; ++d) {
    const Moments s = moments(ClusterNoise::enlarge, kDraws,
                              [d](const BoxPerturbation& p) { return p.scale[d]; });
    EXPECT_NEAR(s.mean, 1.05, 0.002) << "dimension " << d;  // sd of the mean: 0.0002
    EXPECT_GE(s.min, 1.0);
    EXPECT_LT(s.max, 1.1);
    EXPECT_GT(s.max, 1.099);
    const Moments sh = moments(ClusterNoise::enlarge, 1000,
                               [d](const BoxPerturbation& p) { return std::fabs(p.shift[d]); });
    EXPECT_EQ(sh.max, 0.0);
  }
  const Moments r = moments(ClusterNoise::enlarge, 1000,
                            [](const BoxPerturbation& p) { return std::fabs(p.rotation); });
  EXPECT_EQ(r.max, 0.0);
}

TEST(NoiseDrawTest, Noise1ShiftsATenthAndEnlargesUpToHalf) {
  for (std::size_t d = 0; d < 3; ++d) {
    const Moments s = moments(ClusterNoise::shift_enlarge, kDraws,
                              [d](const BoxPerturbation& p) { return p.scale[d]; });
    EXPECT_NEAR(s.mean, 1.25, 0.005);
    EXPECT_GE(s.min, 1.0);
    EXPECT_LT(s.max, 1.5);
    const Moments sh = moments(ClusterNoise::shift_enlarge, kDraws,
                               [d](const BoxPerturbation& p) { return p.shift[d]; });
    EXPECT_NEAR(sh.mean, 0.0, 0.002);
    EXPECT_GE(sh.min, -0.1);
    EXPECT_LE(sh.max, 0.1);
    EXPECT_GT(sh.max, 0.099);
  }
  const Moments r = moments(ClusterNoise::shift_enlarge, 1000,
                            [](const BoxPerturbation& p) { return std::fabs(p.rotation); });
  EXPECT_EQ(r.max, 0.0);
}

TEST(NoiseDrawTest, Noise2ShiftsTwoTenthsEnlargesAFifthRotatesFifteenDegrees) {
  const Moments s = moments(ClusterNoise::shift_enlarge_rotate, kDraws,
                            [](const BoxPerturbation& p) { return p.scale[1]; });
  EXPECT_NEAR(s.mean, 1.1, 0.002);
  EXPECT_LT(s.max, 1.2);
  const Moments sh = moments(ClusterNoise::shift_enlarge_rotate, kDraws,
                             [](const BoxPerturbation& p) { return std::fabs(p.shift[2]); });
  EXPECT_NEAR(sh.mean, 0.1, 0.002);  // |U[-0.2, 0.2]| has mean 0.1
  EXPECT_LE(sh.max, 0.2);
  const Moments r = moments(ClusterNoise::shift_enlarge_rotate, kDraws,
                            [](const BoxPerturbation& p) { return p.rotation; });
  EXPECT_NEAR(r.mean, 0.0, 0.2 * kDeg);
  EXPECT_GE(r.min, -15.0 * kDeg - 1e-6);
  EXPECT_LE(r.max, 15.0 * kDeg + 1e-6);
  EXPECT_GT(r.max, 14.9 * kDeg);
}

TEST(NoiseDrawTest, DimensionsAreIndependent) {
  Rng rng = make_rng(5, Stream::cluster, 0);
  double sl = 0.0, sw = 0.0, sll = 0.0, sww = 0.0, slw = 0.0;
  for (int i = 0; i < kDraws; ++i) {
    const auto p = draw_perturbation(ClusterNoise::enlarge, rng);
    sl += p.scale[0];
    sw += p.scale[1];
    sll += p.scale[0] * p.scale[0];
    sww += p.scale[1] * p.scale[1];
    slw += p.scale[0] * p.scale[1];
  }
  const double n = kDraws;
  const double cov = slw / n - (sl / n) * (sw / n);
  const double corr =
      cov / std::sqrt((sll / n - (sl / n) * (sl / n)) * (sww / n - (sw / n) * (sw / n)));
  EXPECT_LT(std::fabs(corr), 0.03);
}

TEST(NoiseDrawTest, ApplyKeepsCentreAndYawForScaleOnly) {
  const geometry::Box b{1.0F, 2.0F, 0.5F, 4.0F, 2.0F, 1.5F, 3.0F};
  BoxPerturbation p;
  p.scale = {1.1F, 1.0F, 1.05F};
  const geometry::Box e = apply(b, p);
  EXPECT_EQ(e.x, b.x);
  EXPECT_EQ(e.yaw, b.yaw);
  EXPECT_FLOAT_EQ(e.l, 4.4F);
  EXPECT_FLOAT_EQ(e.h, 1.575F);
  p.rotation = 0.3F;  // 3.3 rad wraps to 3.3 - 2 pi
  EXPECT_NEAR(apply(b, p).yaw, 3.3 - 2.0 * std::numbers::pi, 1e-5);
  Rng rng(1);
  EXPECT_THROW((void)draw_perturbation(ClusterNoise::clicks, rng), LabelError);
}

// A street corner: a car, a pedestrian and a cyclist filled with points, on flat ground just
// below their boxes.
io::Frame street(bool with_instances) {
  io::Frame f;
  f.id = "street";
  add_ground(f, -10.0F, 10.0F, -10.0F, 10.0F, 0.25F, -0.02F);
  add_object(f, io::ObjectType::car, {0.0F, 0.0F, 0.78F, 3.9F, 1.6F, 1.56F, 0.3F}, 12);
  add_object(f, io::ObjectType::pedestrian, {5.0F, 3.0F, 0.865F, 0.8F, 0.6F, 1.73F, 1.2F}, 8);
  add_object(f, io::ObjectType::cyclist, {-5.0F, -4.0F, 0.865F, 1.76F, 0.6F, 1.73F, -1.0F}, 8);
  if (!with_instances) {
    f.instance.clear();
    f.point_class.clear();
  }
  return f;
}

TEST(NoiseMiouTest, Noise0ClustersHoldEveryTruePointOfATightBox) {
  const std::vector<io::Frame> frames{street(true)};
  LabelConfig cfg;
  cfg.mode = BudgetMode::all_clusters;
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    cfg.seed = seed;
    const LabelSet set = make_label_set(frames, cfg);
    const FrameTruth truth(frames[0]);
    ASSERT_EQ(set.frames[0].clusters.size(), 3U);
    for (const auto& c : set.frames[0].clusters) {
      for (const std::uint32_t id : truth.point_ids(c.object)) {
        ASSERT_TRUE(std::binary_search(c.point_ids.begin(), c.point_ids.end(), id))
            << "seed " << seed << " object " << c.object << " point " << id;
      }
    }
  }
}

double mean_miou(const std::vector<io::Frame>& frames, ClusterNoise noise, int seeds) {
  LabelConfig cfg;
  cfg.mode = BudgetMode::all_clusters;
  cfg.noise = noise;
  double sum = 0.0;
  for (int s = 0; s < seeds; ++s) {
    cfg.seed = static_cast<std::uint64_t>(s);
    sum += noise_miou(frames, make_label_set(frames, cfg)).mean_iou;
  }
  return sum / seeds;
}

TEST(NoiseMiouTest, HarderNoiseScoresLower) {
  for (const bool instances : {true, false}) {
    const std::vector<io::Frame> frames{street(instances)};
    const double m0 = mean_miou(frames, ClusterNoise::enlarge, 20);
    const double m1 = mean_miou(frames, ClusterNoise::shift_enlarge, 20);
    const double m2 = mean_miou(frames, ClusterNoise::shift_enlarge_rotate, 20);
    EXPECT_GT(m0, m1) << "instances " << instances;
    EXPECT_GT(m0, m2) << "instances " << instances;
    EXPECT_GT(m0, 0.5);
    EXPECT_LT(m0, 1.0);  // ground just below the boxes joins the enlarged clusters
    EXPECT_GT(m2, 0.3);
  }
}

TEST(NoiseMiouTest, HandComputedIou) {
  io::Frame f;
  f.id = "f";
  for (int i = 0; i < 10; ++i) {
    f.points.push_back(testing::point(static_cast<float>(i), 0.0F, 0.0F));
    f.instance.push_back(i < 5 ? 0 : (i < 8 ? 1 : -1));
    f.point_class.push_back(io::PointClass::car);
  }
  io::Object a;
  a.type = io::ObjectType::car;
  a.box = {2.0F, 0.0F, 0.0F, 4.0F, 1.0F, 1.0F, 0.0F};
  a.instance_id = 0;
  io::Object b = a;
  b.type = io::ObjectType::cyclist;
  b.instance_id = 1;
  f.objects = {a, b};
  const std::vector<io::Frame> frames{f};

  LabelSet set;
  set.frames.resize(1);
  set.frames[0].frame_id = "f";
  set.frames[0].num_objects = 2;
  set.frames[0].clusters.push_back(
      make_cluster(f.points, {2, 3, 4, 5, 6, 7}, io::ObjectClass::car, 0));
  NoiseReport r = noise_miou(frames, set);
  EXPECT_EQ(r.clusters, 1U);
  EXPECT_DOUBLE_EQ(r.mean_iou, 3.0 / 8.0);  // |C ∩ I| = 3 (2, 3, 4), |C ∪ I| = 8 (0..7)
  EXPECT_DOUBLE_EQ(r.class_mean_iou[0], 3.0 / 8.0);

  set.frames[0].dropped_clusters = {1};  // a cluster that caught nothing scores 0
  r = noise_miou(frames, set);
  EXPECT_EQ(r.clusters, 2U);
  EXPECT_EQ(r.dropped, 1U);
  EXPECT_DOUBLE_EQ(r.mean_iou, 3.0 / 16.0);
  EXPECT_DOUBLE_EQ(r.min_iou, 0.0);
  EXPECT_EQ(r.class_clusters[2], 1U);

  // Without per-point instances the truth is the points inside the box: x in [0, 4].
  io::Frame kitti = f;
  kitti.instance.clear();
  kitti.point_class.clear();
  set.frames[0].dropped_clusters.clear();
  r = noise_miou(std::vector<io::Frame>{kitti}, set);
  EXPECT_DOUBLE_EQ(r.mean_iou, 3.0 / 8.0);
}

TEST(NoiseMiouTest, EmptyNoisyClustersAreDroppedNotFaked) {
  // A pedestrian seen by one point at a corner of its box: a 20 cm shift often loses it.
  io::Frame f;
  f.id = "sparse";
  const geometry::Box box{10.0F, 0.0F, 0.0F, 0.8F, 0.6F, 1.7F, 0.0F};
  f.points.push_back(testing::point(10.39F, 0.29F, 0.84F));
  f.instance.push_back(0);
  f.point_class.push_back(io::PointClass::pedestrian);
  io::Object o;
  o.type = io::ObjectType::pedestrian;
  o.box = box;
  o.instance_id = 0;
  f.objects.push_back(o);
  const std::vector<io::Frame> frames{f};
  LabelConfig cfg;
  cfg.mode = BudgetMode::all_clusters;
  cfg.noise = ClusterNoise::shift_enlarge_rotate;
  std::size_t dropped = 0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    cfg.seed = seed;
    const LabelSet set = make_label_set(frames, cfg);
    const FrameLabels& fl = set.frames[0];
    ASSERT_EQ(fl.clusters.size() + fl.dropped_clusters.size(), 1U);
    EXPECT_EQ(fl.num_objects, 1U);
    dropped += fl.dropped_clusters.size();
    const NoiseReport r = noise_miou(frames, set);
    EXPECT_DOUBLE_EQ(r.mean_iou, fl.clusters.empty() ? 0.0 : 1.0);
  }
  EXPECT_GT(dropped, 5U);
  EXPECT_LT(dropped, 45U);
  // Noise 0 only grows the box: it never loses the point.
  cfg.noise = ClusterNoise::enlarge;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    cfg.seed = seed;
    EXPECT_EQ(make_label_set(frames, cfg).frames[0].clusters.size(), 1U);
  }
}

}  // namespace
}  // namespace mixsup::labels
