#include "mixsup/train/assign/gt_database.hpp"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "mixsup/geometry/iou.hpp"
#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/labels/cluster.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/error.hpp"

#include "scene.hpp"

namespace mixsup::train {
namespace {

using testing::add_cluster;
using testing::fill_box;

void add_object(io::Frame& f, io::ObjectType type, const geometry::Box& box, int n) {
  io::Object o;
  o.type = type;
  o.box = box;
  o.instance_id = static_cast<std::int32_t>(f.objects.size());
  o.num_points = n * n * n;
  fill_box(f.points, box, n);
  f.objects.push_back(o);
}

// Four objects, two of them box labels and two clusters.
struct World {
  std::vector<io::Frame> frames;
  labels::LabelSet set;
};

World make_world() {
  World w;
  io::Frame f;
  f.id = "000007";
  add_object(f, io::ObjectType::car, {10.0F, 0.0F, -1.0F, 4.0F, 1.8F, 1.5F, 0.2F}, 4);
  add_object(f, io::ObjectType::car, {20.0F, 5.0F, -1.0F, 4.0F, 1.8F, 1.5F, 0.0F}, 4);
  add_object(f, io::ObjectType::pedestrian, {15.0F, -6.0F, -1.0F, 0.6F, 0.6F, 1.7F, 0.0F}, 3);
  add_object(f, io::ObjectType::cyclist, {25.0F, -3.0F, -1.0F, 1.8F, 0.6F, 1.7F, 1.0F}, 3);
  labels::FrameLabels fl;
  fl.frame_id = f.id;
  fl.num_objects = 4;
  fl.boxes.push_back({0, io::ObjectClass::car, f.objects[0].box});
  fl.boxes.push_back({2, io::ObjectClass::pedestrian, f.objects[2].box});
  for (const std::uint32_t o : {1U, 3U}) {
    const auto cls = *io::label_class(f.objects[o].type);
    fl.clusters.push_back(labels::make_cluster(
        f.points, labels::point_ids_in_box(f.points, f.objects[o].box, geometry::Region::box3d),
        cls, o));
  }
  w.set.frames.push_back(fl);
  w.frames.push_back(std::move(f));
  return w;
}

TEST(GtDatabaseTest, HoldsBoxLabelsOnlyWithTheirPointsRelativeToTheBox) {
  const World w = make_world();
  const GtDatabase db = GtDatabase::build(w.frames, w.set);
  ASSERT_EQ(db.size(), 2U);
  ASSERT_EQ(db.entries(io::ObjectClass::car).size(), 1U);
  ASSERT_EQ(db.entries(io::ObjectClass::pedestrian).size(), 1U);
  EXPECT_TRUE(db.entries(io::ObjectClass::cyclist).empty());  // the cyclist is a cluster
  const DatabaseEntry& car = db.entries(io::ObjectClass::car)[0];
  EXPECT_EQ(car.object, 0U);  // not object 1, the car cluster
  EXPECT_EQ(car.frame_id, "000007");
  EXPECT_EQ(car.frame_index, 0U);
  ASSERT_EQ(car.points.size(), 64U);
  for (const geometry::Point& p : car.points) {
    const geometry::Point abs{p.x + car.box.x, p.y + car.box.y, p.z + car.box.z, p.intensity};
    EXPECT_TRUE(geometry::point_in_box(abs, car.box, geometry::Region::box3d, 1e-5F));
    EXPECT_LT(std::hypot(p.x, p.y), 2.5F);  // relative, not absolute
  }
  EXPECT_EQ(db.entries(io::ObjectClass::pedestrian)[0].object, 2U);
}

TEST(GtDatabaseTest, MinPointsAndMismatchedLabels) {
  const World w = make_world();
  DatabaseConfig cfg;
  cfg.min_points = {65, 27, 0};  // the car has 64 points, the pedestrian 27
  const GtDatabase db = GtDatabase::build(w.frames, w.set, cfg);
  EXPECT_TRUE(db.entries(io::ObjectClass::car).empty());
  EXPECT_EQ(db.entries(io::ObjectClass::pedestrian).size(), 1U);
  World bad = make_world();
  bad.set.frames[0].frame_id = "other";
  EXPECT_THROW((void)GtDatabase::build(bad.frames, bad.set), AssignError);
}

TEST(GtDatabaseTest, FromAGeneratedLabelSetEveryEntryIsABoxLabel) {
  std::vector<io::Frame> frames(3);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].id = "f" + std::to_string(i);
    for (int k = 0; k < 8; ++k) {
      const auto type = k % 3 == 0 ? io::ObjectType::pedestrian : io::ObjectType::car;
      add_object(frames[i], type,
                 {6.0F * static_cast<float>(k), static_cast<float>(i), -1.0F, 2.0F, 1.0F, 1.5F,
                  0.1F * static_cast<float>(k)},
                 3);
    }
  }
  labels::LabelConfig lc;
  lc.share = 0.5;
  lc.seed = 3;
  const labels::LabelSet set = labels::make_label_set(frames, lc);
  ASSERT_GT(set.num_clusters(), 0U);
  DatabaseConfig cfg;
  cfg.min_points = {0, 0, 0};
  const GtDatabase db = GtDatabase::build(frames, set, cfg);
  EXPECT_EQ(db.size(), set.num_boxes());
  for (std::size_t k = 0; k < 3; ++k) {
    for (const DatabaseEntry& e : db.entries(static_cast<io::ObjectClass>(k))) {
      const auto& boxes = set.frames[e.frame_index].boxes;
      EXPECT_TRUE(std::any_of(boxes.begin(), boxes.end(),
                              [&](const labels::BoxLabel& b) { return b.object == e.object; }));
      const auto& clusters = set.frames[e.frame_index].clusters;
      EXPECT_TRUE(
          std::none_of(clusters.begin(), clusters.end(),
                       [&](const labels::ClusterLabel& c) { return c.object == e.object; }));
    }
  }
}

DatabaseEntry entry(io::ObjectClass cls, const geometry::Box& box, int n) {
  DatabaseEntry e;
  e.cls = cls;
  e.box = box;
  std::vector<geometry::Point> pts;
  fill_box(pts, box, n);
  for (const geometry::Point& p : pts) {
    e.points.push_back({p.x - box.x, p.y - box.y, p.z - box.z, 0.9F});
  }
  e.frame_id = "src";
  return e;
}

PasteConfig cars_only(std::uint32_t n) {
  PasteConfig c;
  c.attempts = {n, 0, 0};
  return c;
}

TEST(CopyPasteTest, PastedObjectBecomesABoxLabelAndHidesThePointsInside) {
  GtDatabase db;
  const geometry::Box box{30.0F, 10.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.5F};
  db.add(entry(io::ObjectClass::car, box, 3));
  Sample s;
  // Points inside the pasted box (to be removed), one above it (kept: 3D test) and far ones.
  fill_box(s.points, box, 2);
  s.points.push_back({30.0F, 10.0F, 3.0F, 0.1F});
  s.points.push_back({0.0F, 0.0F, 0.0F, 0.1F});
  s.points.push_back({-5.0F, 3.0F, 0.0F, 0.1F});
  const geometry::Box own{5.0F, -5.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F};
  s.boxes.push_back({io::ObjectClass::car, own});
  const geometry::Box ped{-10.0F, -10.0F, -1.0F, 0.6F, 0.6F, 1.7F, 0.0F};
  add_cluster(s, io::ObjectClass::pedestrian, fill_box(s.points, ped, 2));
  const std::vector<geometry::Point> cluster_before = [&] {
    std::vector<geometry::Point> v;
    for (const std::uint32_t id : s.clusters[0].point_ids) {
      v.push_back(s.points[id]);
    }
    return v;
  }();
  const std::size_t before = s.points.size();
  labels::Rng rng(1);
  const PasteReport r = copy_paste(db, cars_only(15), rng, s);
  EXPECT_EQ(r.attempted[0], 1U);  // one entry: min(15, 1) attempts
  EXPECT_EQ(r.pasted[0], 1U);
  EXPECT_EQ(r.removed_points, 8U);
  EXPECT_EQ(r.added_points, 27U);
  EXPECT_EQ(s.points.size(), before - 8 + 27);
  ASSERT_EQ(s.boxes.size(), 2U);
  EXPECT_EQ(s.boxes[1].cls, io::ObjectClass::car);
  EXPECT_EQ(s.boxes[1].box.x, box.x);
  EXPECT_EQ(s.boxes[1].box.yaw, box.yaw);
  std::size_t inside = 0;
  for (const geometry::Point& p : s.points) {
    if (geometry::point_in_box(p, box, geometry::Region::box3d, 1e-4F)) {
      ++inside;
      EXPECT_EQ(p.intensity, 0.9F);  // only the pasted object's own points
    }
  }
  EXPECT_EQ(inside, 27U);
  EXPECT_TRUE(std::any_of(s.points.begin(), s.points.end(),
                          [](const geometry::Point& p) { return p.z == 3.0F; }));
  // The cluster's ids were remapped to the same points.
  ASSERT_EQ(s.clusters[0].point_ids.size(), cluster_before.size());
  for (std::size_t i = 0; i < cluster_before.size(); ++i) {
    const geometry::Point& p = s.points[s.clusters[0].point_ids[i]];
    EXPECT_EQ(p.x, cluster_before[i].x);
    EXPECT_EQ(p.y, cluster_before[i].y);
  }
}

TEST(CopyPasteTest, RejectsOverlapWithABoxLabelButNotAMereTouch) {
  GtDatabase db;
  const geometry::Box pasted{10.0F, 0.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F};  // x in [8, 12]
  db.add(entry(io::ObjectClass::car, pasted, 2));
  for (const float x : {13.9F, 14.0F}) {  // box label x in [x - 2, x + 2]
    Sample s;
    s.boxes.push_back({io::ObjectClass::car, {x, 0.5F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F}});
    labels::Rng rng(2);
    const PasteReport r = copy_paste(db, cars_only(1), rng, s);
    const bool overlaps = geometry::iou_bev(s.boxes[0].box, pasted) > 0.0F;
    EXPECT_EQ(overlaps, x < 14.0F);
    EXPECT_EQ(r.rejected_box[0], overlaps ? 1U : 0U) << x;
    EXPECT_EQ(r.pasted[0], overlaps ? 0U : 1U) << x;
    EXPECT_EQ(s.boxes.size(), overlaps ? 1U : 2U);
  }
}

TEST(CopyPasteTest, RejectsAPasteThatOverlapsAnEarlierPaste) {
  GtDatabase db;
  db.add(entry(io::ObjectClass::car, {10.0F, 0.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F}, 2));
  db.add(entry(io::ObjectClass::car, {11.0F, 0.5F, -1.0F, 4.0F, 2.0F, 1.5F, 0.3F}, 2));
  db.add(entry(io::ObjectClass::cyclist, {10.5F, 0.0F, -1.0F, 1.8F, 0.6F, 1.7F, 0.0F}, 2));
  Sample s;
  PasteConfig cfg;
  cfg.attempts = {2, 0, 5};
  labels::Rng rng(3);
  const PasteReport r = copy_paste(db, cfg, rng, s);
  EXPECT_EQ(r.attempted[0], 2U);
  EXPECT_EQ(r.pasted[0], 1U);
  EXPECT_EQ(r.rejected_box[0], 1U);
  EXPECT_EQ(r.rejected_box[2], 1U);  // the cyclist lies inside the car pasted before it
  EXPECT_EQ(s.boxes.size(), 1U);
}

TEST(CopyPasteTest, RejectsAPasteWithinAClusterCircle) {
  GtDatabase db;
  const geometry::Box pasted{10.0F, 0.0F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F};  // x in [8, 12]
  db.add(entry(io::ObjectClass::car, pasted, 2));
  EXPECT_NEAR(bev_distance_to_box(pasted, 13.0, 0.0), 1.0, 1e-6);
  EXPECT_NEAR(bev_distance_to_box(pasted, 15.0, 5.0), 5.0, 1e-6);  // from the corner (12, 1)
  EXPECT_EQ(bev_distance_to_box(pasted, 10.0, 0.5), 0.0);
  for (const float gap : {-0.02F, 0.02F}) {
    Sample s;
    SampleCluster c;
    c.cls = io::ObjectClass::pedestrian;
    c.radius = 0.75F;
    c.centre = {12.0F + c.radius + gap, 0.0F, -1.0F};
    s.clusters.push_back(c);
    labels::Rng rng(4);
    const PasteReport r = copy_paste(db, cars_only(1), rng, s);
    EXPECT_EQ(r.rejected_cluster[0], gap < 0.0F ? 1U : 0U) << gap;
    EXPECT_EQ(r.pasted[0], gap < 0.0F ? 0U : 1U) << gap;
    EXPECT_EQ(s.boxes.size(), gap < 0.0F ? 0U : 1U);
  }
}

TEST(CopyPasteTest, RemovesExactlyThePointsInsideThePastedBoxes) {
  GtDatabase db;
  labels::Rng place(21);
  for (int i = 0; i < 20; ++i) {
    db.add(entry(io::ObjectClass::car,
                 {static_cast<float>(labels::uniform(place, -20.0, 20.0)),
                  static_cast<float>(labels::uniform(place, -20.0, 20.0)), -1.0F, 4.0F, 1.8F, 1.5F,
                  static_cast<float>(labels::uniform(place, -3.0, 3.0))},
                 2));
  }
  Sample s;
  for (int i = 0; i < 5000; ++i) {
    s.points.push_back({static_cast<float>(labels::uniform(place, -25.0, 25.0)),
                        static_cast<float>(labels::uniform(place, -25.0, 25.0)),
                        static_cast<float>(labels::uniform(place, -2.0, 0.0)), 0.1F});
  }
  const Sample before = s;
  labels::Rng rng(8);
  const PasteReport r = copy_paste(db, cars_only(20), rng, s);
  ASSERT_GT(r.pasted[0], 3U);
  std::vector<std::uint8_t> hidden(before.points.size(), 0);
  for (std::size_t b = before.boxes.size(); b < s.boxes.size(); ++b) {
    std::vector<std::uint8_t> m(before.points.size());
    ASSERT_EQ(
        geometry::points_in_box(before.points, s.boxes[b].box, geometry::Region::box3d, 0.0F, m),
        geometry::Status::ok);
    for (std::size_t i = 0; i < m.size(); ++i) {
      hidden[i] = static_cast<std::uint8_t>(hidden[i] | m[i]);
    }
  }
  std::vector<geometry::Point> kept;
  for (std::size_t i = 0; i < hidden.size(); ++i) {
    if (hidden[i] == 0) {
      kept.push_back(before.points[i]);
    }
  }
  EXPECT_GT(before.points.size() - kept.size(), 0U);
  EXPECT_EQ(r.removed_points, before.points.size() - kept.size());
  ASSERT_EQ(s.points.size(), kept.size() + r.added_points);
  for (std::size_t i = 0; i < kept.size(); ++i) {  // the survivors, in their order
    ASSERT_EQ(s.points[i].x, kept[i].x) << i;
    ASSERT_EQ(s.points[i].y, kept[i].y) << i;
  }
}

TEST(CopyPasteTest, SameSeedSamePastes) {
  GtDatabase db;
  for (int i = 0; i < 30; ++i) {
    const float a = 0.21F * static_cast<float>(i);
    db.add(entry(io::ObjectClass::car,
                 {20.0F * std::cos(a), 20.0F * std::sin(a), -1.0F, 4.0F, 1.8F, 1.5F, a}, 2));
  }
  const auto run = [&](std::uint64_t seed) {
    Sample s;
    labels::Rng rng(seed);
    (void)copy_paste(db, cars_only(6), rng, s);
    std::vector<float> xs;
    for (const SampleBox& b : s.boxes) {
      xs.push_back(b.box.x);
    }
    return xs;
  };
  EXPECT_EQ(run(9), run(9));
  EXPECT_NE(run(9), run(10));
}

}  // namespace
}  // namespace mixsup::train
