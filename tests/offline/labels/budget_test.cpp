#include "mixsup/labels/budget.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "mixsup/labels/error.hpp"
#include "mixsup/labels/label_set.hpp"

#include "frames.hpp"

namespace mixsup::labels {
namespace {

using testing::make_dataset;

std::vector<ObjectRef> all_objects(const std::vector<io::Frame>& frames) {
  std::vector<ObjectRef> out;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto refs = labellable_objects(frames[f], static_cast<std::uint32_t>(f));
    out.insert(out.end(), refs.begin(), refs.end());
  }
  return out;
}

std::array<std::size_t, 3> boxes_per_class(const std::vector<ObjectRef>& objects,
                                           const std::vector<std::uint8_t>& selected) {
  std::array<std::size_t, 3> n{};
  for (std::size_t i = 0; i < objects.size(); ++i) {
    n[static_cast<std::size_t>(objects[i].cls)] += selected[i];
  }
  return n;
}

std::size_t total(const std::array<std::size_t, 3>& n) {
  return n[0] + n[1] + n[2];
}

TEST(LabellableTest, OnlyLabelClassesWithPoints) {
  const auto frames = make_dataset(3, 5, {1, 1, 1}, 4);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto refs = labellable_objects(frames[f], static_cast<std::uint32_t>(f));
    // 5 label-class objects; the Van, the DontCare row and the empty Car are left out.
    ASSERT_EQ(refs.size(), 5U);
    for (std::size_t i = 0; i < refs.size(); ++i) {
      EXPECT_EQ(refs[i].frame, f);
      EXPECT_EQ(refs[i].object, i);
      EXPECT_EQ(refs[i].cls, *io::label_class(frames[f].objects[i].type));
    }
  }
}

TEST(LabellableTest, KittiLikeFrameCountsPointsInsideTheBox) {
  io::Frame f;
  f.points = {testing::point(0.0F, 0.0F, 0.0F), testing::point(10.0F, 0.0F, 0.0F)};
  io::Object a;  // holds point 0
  a.type = io::ObjectType::pedestrian;
  a.box = {0.0F, 0.0F, 0.0F, 1.0F, 1.0F, 2.0F, 0.0F};
  io::Object b = a;  // holds none
  b.box.x = 5.0F;
  f.objects = {a, b};
  const auto refs = labellable_objects(f, 0);
  ASSERT_EQ(refs.size(), 1U);
  EXPECT_EQ(refs[0].object, 0U);
}

TEST(BudgetTest, ShareCountRounds) {
  EXPECT_EQ(share_count(0.1, 1000), 100U);
  EXPECT_EQ(share_count(0.01, 1000), 10U);
  EXPECT_EQ(share_count(0.1, 25), 3U);  // 2.5 rounds half away from zero
  EXPECT_EQ(share_count(0.1, 24), 2U);
  EXPECT_EQ(share_count(0.0, 24), 0U);
  EXPECT_EQ(share_count(1.0, 24), 24U);
}

TEST(BudgetTest, BoxSharesAreExact) {
  const auto frames = make_dataset(250, 8, {6, 2, 1}, 11);  // 2000 objects
  const auto objects = all_objects(frames);
  ASSERT_EQ(objects.size(), 2000U);
  for (const double share : {0.1, 0.01, 0.25, 0.5, 0.037, 1.0}) {
    for (const std::uint64_t seed : {0ULL, 1ULL, 2ULL, 17ULL, 123456789ULL}) {
      const auto sel = select_box_objects(objects, share, {}, seed);
      const auto n = boxes_per_class(objects, sel);
      EXPECT_EQ(total(n), static_cast<std::size_t>(std::llround(share * 2000.0)))
          << "share " << share << " seed " << seed;
      for (const std::size_t c : n) {
        EXPECT_GE(c, 1U);
      }
    }
  }
}

TEST(BudgetTest, RareClassKeepsABoxAtOnePercent) {
  // 997 cars and 3 cyclists: a uniform 1 % draw (10 boxes) misses every cyclist 97 % of the time.
  std::vector<ObjectRef> objects(1000);
  for (std::size_t i = 0; i < objects.size(); ++i) {
    objects[i] = {static_cast<std::uint32_t>(i / 10), static_cast<std::uint32_t>(i % 10),
                  i % 333 == 5 ? io::ObjectClass::cyclist : io::ObjectClass::car};
  }
  ASSERT_EQ(std::count_if(objects.begin(), objects.end(),
                          [](const ObjectRef& r) { return r.cls == io::ObjectClass::cyclist; }),
            3);
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const auto n = boxes_per_class(objects, select_box_objects(objects, 0.01, {}, seed));
    EXPECT_EQ(total(n), 10U) << "seed " << seed;
    EXPECT_GE(n[2], 1U) << "seed " << seed;
    EXPECT_EQ(n[1], 0U);  // no pedestrian in the data
  }
}

TEST(BudgetTest, TinyShareStillGivesEveryClassABox) {
  const auto frames = make_dataset(100, 10, {1, 1, 1}, 3);
  const auto objects = all_objects(frames);
  const auto n = boxes_per_class(objects, select_box_objects(objects, 0.001, {}, 5));
  EXPECT_EQ(n, (std::array<std::size_t, 3>{1, 1, 1}));  // round(0.001 * 1000) = 1 < 3 classes
}

TEST(BudgetTest, BoostGivesTheRareClassItsOwnShare) {
  const auto frames = make_dataset(300, 6, {10, 4, 1}, 8);
  const auto objects = all_objects(frames);
  std::array<std::size_t, 3> members{};
  for (const auto& r : objects) {
    ++members[static_cast<std::size_t>(r.cls)];
  }
  ASSERT_GT(members[2], 20U);
  std::array<std::optional<double>, 3> boost{};
  boost[2] = 0.5;
  for (const std::uint64_t seed : {1ULL, 2ULL, 3ULL}) {
    const auto n = boxes_per_class(objects, select_box_objects(objects, 0.1, boost, seed));
    EXPECT_EQ(n[2], static_cast<std::size_t>(std::llround(0.5 * static_cast<double>(members[2]))));
    EXPECT_EQ(n[0] + n[1], static_cast<std::size_t>(
                               std::llround(0.1 * static_cast<double>(members[0] + members[1]))));
    EXPECT_GE(n[0], 1U);
    EXPECT_GE(n[1], 1U);
  }
  // A boost of 0 still leaves the class one box.
  boost[2] = 0.0;
  EXPECT_EQ(boxes_per_class(objects, select_box_objects(objects, 0.1, boost, 1))[2], 1U);
}

TEST(BudgetTest, ChoiceIsPerObjectNotPerFrame) {
  // 100 frames of 10 objects, 10 %: a per-frame choice would touch 10 frames; a per-object one
  // touches about 100 * (1 - C(990, 100) / C(1000, 100)) = 65.
  const auto frames = make_dataset(100, 10, {1, 1, 1}, 21);
  const auto objects = all_objects(frames);
  const auto sel = select_box_objects(objects, 0.1, {}, 9);
  std::set<std::uint32_t> touched;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (sel[i] != 0) {
      touched.insert(objects[i].frame);
    }
  }
  EXPECT_GT(touched.size(), 45U);
  EXPECT_LT(touched.size(), 85U);
}

TEST(BudgetTest, EveryObjectIsEquallyLikely) {
  const auto frames = make_dataset(20, 10, {1, 1, 1}, 2);
  const auto objects = all_objects(frames);  // 200 objects
  std::vector<int> hits(objects.size(), 0);
  constexpr int kSeeds = 500;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const auto sel = select_box_objects(objects, 0.1, {}, static_cast<std::uint64_t>(seed));
    for (std::size_t i = 0; i < sel.size(); ++i) {
      hits[i] += sel[i];
    }
  }
  // Expected 50 per object, sd about 6.7.
  for (std::size_t i = 0; i < hits.size(); ++i) {
    EXPECT_GT(hits[i], 25) << "object " << i;
    EXPECT_LT(hits[i], 75) << "object " << i;
  }
}

TEST(BudgetTest, SeedDecides) {
  const auto frames = make_dataset(50, 8, {3, 2, 1}, 5);
  const auto objects = all_objects(frames);
  EXPECT_EQ(select_box_objects(objects, 0.1, {}, 42), select_box_objects(objects, 0.1, {}, 42));
  EXPECT_NE(select_box_objects(objects, 0.1, {}, 42), select_box_objects(objects, 0.1, {}, 43));
  EXPECT_EQ(select_frames(200, 0.1, 7), select_frames(200, 0.1, 7));
  EXPECT_NE(select_frames(200, 0.1, 7), select_frames(200, 0.1, 8));
}

TEST(BudgetTest, RejectsBadShares) {
  const std::vector<ObjectRef> objects(3);
  EXPECT_THROW((void)select_box_objects(objects, 1.5, {}, 0), LabelError);
  EXPECT_THROW((void)select_box_objects(objects, std::nan(""), {}, 0), LabelError);
  std::array<std::optional<double>, 3> boost{};
  boost[1] = -0.1;
  EXPECT_THROW((void)select_box_objects(objects, 0.1, boost, 0), LabelError);
  EXPECT_THROW((void)select_frames(10, -0.5, 0), LabelError);
}

TEST(LabelSetTest, FrameShareTakesAllBoxesOfExactlyItsFrames) {
  const auto frames = make_dataset(200, 5, {3, 2, 1}, 13);
  for (const double share : {0.1, 0.01, 0.333}) {
    LabelConfig cfg;
    cfg.mode = BudgetMode::frame_share;
    cfg.share = share;
    cfg.seed = 77;
    const LabelSet set = make_label_set(frames, cfg);
    std::size_t with_boxes = 0;
    for (const auto& f : set.frames) {
      EXPECT_TRUE(f.clusters.empty());
      EXPECT_TRUE(f.dropped_clusters.empty());
      EXPECT_EQ(f.num_objects, 5U);
      if (!f.boxes.empty()) {
        ++with_boxes;
        EXPECT_EQ(f.boxes.size(), f.num_objects);  // all of them
      }
    }
    EXPECT_EQ(with_boxes, static_cast<std::size_t>(std::llround(share * 200.0)));
    EXPECT_EQ(set.num_boxes(), with_boxes * 5);
    EXPECT_EQ(set.num_objects(), 1000U);
  }
}

TEST(LabelSetTest, BoxShareLabelsEveryObjectOnce) {
  const auto frames = make_dataset(60, 7, {4, 2, 1}, 3);
  LabelConfig cfg;
  cfg.share = 0.1;
  cfg.seed = 5;
  const LabelSet set = make_label_set(frames, cfg, "hand-made");
  EXPECT_EQ(set.dataset, "hand-made");
  EXPECT_EQ(set.num_objects(), 420U);
  EXPECT_EQ(set.num_boxes(), 42U);
  EXPECT_EQ(set.num_boxes() + set.num_clusters(), 420U);  // noise 0 never drops a cluster
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const FrameLabels& labels = set.frames[f];
    EXPECT_EQ(labels.frame_id, frames[f].id);
    EXPECT_EQ(labels.skipped_empty, 1U);  // the Car with no point
    std::vector<int> seen(frames[f].objects.size(), 0);
    for (const auto& b : labels.boxes) {
      ++seen[b.object];
      const auto& truth = frames[f].objects[b.object].box;
      EXPECT_EQ(b.box.x, truth.x);
      EXPECT_EQ(b.box.yaw, truth.yaw);
    }
    for (const auto& c : labels.clusters) {
      ++seen[c.object];
    }
    for (std::size_t o = 0; o < seen.size(); ++o) {
      EXPECT_EQ(seen[o], o < 7 ? 1 : 0) << "frame " << f << " object " << o;
    }
  }
  EXPECT_NO_THROW(check_fits(frames, set));
}

TEST(LabelSetTest, SameSeedSameSetOtherSeedOther) {
  const auto frames = make_dataset(40, 6, {3, 2, 1}, 1);
  LabelConfig cfg;
  cfg.noise = ClusterNoise::shift_enlarge_rotate;
  cfg.seed = 10;
  const LabelSet a = make_label_set(frames, cfg);
  testing::expect_same(a, make_label_set(frames, cfg));
  cfg.seed = 11;
  const LabelSet b = make_label_set(frames, cfg);
  bool differs = false;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    differs =
        differs || a.frames[f].boxes.size() != b.frames[f].boxes.size() ||
        (!a.frames[f].boxes.empty() && a.frames[f].boxes[0].object != b.frames[f].boxes[0].object);
  }
  EXPECT_TRUE(differs);
}

TEST(LabelSetTest, AnObjectsNoiseDoesNotDependOnTheBudget) {
  // Each object draws its noise from its own stream, so changing the share changes which
  // objects are boxes but not the cluster of an object that stays a cluster.
  const auto frames = make_dataset(30, 6, {1, 1, 1}, 6);
  LabelConfig cfg;
  cfg.noise = ClusterNoise::shift_enlarge;
  cfg.seed = 3;
  cfg.mode = BudgetMode::all_clusters;
  const LabelSet all = make_label_set(frames, cfg);
  cfg.mode = BudgetMode::box_share;
  cfg.share = 0.3;
  const LabelSet mixed = make_label_set(frames, cfg);
  std::size_t compared = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    for (const auto& c : mixed.frames[f].clusters) {
      const auto& full = all.frames[f].clusters;
      const auto it = std::find_if(full.begin(), full.end(),
                                   [&](const ClusterLabel& x) { return x.object == c.object; });
      ASSERT_NE(it, full.end());
      EXPECT_EQ(it->point_ids, c.point_ids);
      ++compared;
    }
  }
  EXPECT_GT(compared, 100U);
}

TEST(LabelSetTest, RejectsBadConfig) {
  const auto frames = make_dataset(2, 2, {1, 1, 1}, 1);
  LabelConfig cfg;
  cfg.share = 2.0;
  EXPECT_THROW((void)make_label_set(frames, cfg), LabelError);
  cfg.share = 0.1;
  cfg.mode = BudgetMode::frame_share;
  cfg.boost[0] = 0.5;
  try {
    (void)make_label_set(frames, cfg);
    FAIL() << "boost with frame_share must be refused";
  } catch (const LabelError& e) {
    EXPECT_NE(std::string(e.what()).find("box_share only"), std::string::npos) << e.what();
  }
  cfg = {};
  cfg.noise = static_cast<ClusterNoise>(7);
  EXPECT_THROW((void)make_label_set(frames, cfg), LabelError);
  cfg = {};
  cfg.clicks.sigma = -1.0F;
  EXPECT_THROW((void)make_label_set(frames, cfg), LabelError);
}

TEST(LabelSetTest, CheckFitsCatchesAMismatch) {
  const auto frames = make_dataset(3, 3, {1, 1, 1}, 2);
  LabelConfig cfg;
  cfg.mode = BudgetMode::all_clusters;
  LabelSet set = make_label_set(frames, cfg);
  EXPECT_NO_THROW(check_fits(frames, set));
  LabelSet bad = set;
  bad.frames[1].frame_id = "x";
  EXPECT_THROW(check_fits(frames, bad), LabelError);
  bad = set;
  bad.frames[0].clusters.at(0).point_ids.push_back(1000000);
  EXPECT_THROW(check_fits(frames, bad), LabelError);
  bad = set;
  bad.frames[0].boxes.push_back({3, io::ObjectClass::car, {}});  // the Van
  EXPECT_THROW(check_fits(frames, bad), LabelError);
  bad = set;
  bad.frames[0].boxes.push_back(
      {bad.frames[0].clusters[0].object, bad.frames[0].clusters[0].cls, {}});
  EXPECT_THROW(check_fits(frames, bad), LabelError);  // labelled twice
  EXPECT_THROW(check_fits(std::span(frames).first(2), set), LabelError);
}

}  // namespace
}  // namespace mixsup::labels
