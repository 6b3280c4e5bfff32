#include "mixsup/autolabel/auto_labels.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "mixsup/labels/label_set_file.hpp"

namespace mixsup::autolabel {
namespace {

const std::uint8_t kAutoCar = mask_class_code(io::ObjectType::car);
const std::uint8_t kAutoPed = mask_class_code(io::ObjectType::pedestrian);

// Two cars (instances 0 and 1, 30 points each) and 30 clutter points; the segments find car 0,
// put a false mask on the clutter and miss car 1.
struct Case {
  io::Frame frame;
  Segments segments;
};

Case make_case() {
  Case c;
  io::Frame& f = c.frame;
  f.id = "000000";
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < 30; ++i) {
      f.points.push_back(
          {10.0F + 10.0F * static_cast<float>(k), 0.05F * static_cast<float>(i), -1.0F, 0.0F});
      f.instance.push_back(k < 2 ? k : -1);
      f.point_class.push_back(k < 2 ? io::PointClass::car : io::PointClass::clutter);
    }
  }
  for (int k = 0; k < 2; ++k) {
    io::Object o;
    o.type = io::ObjectType::car;
    o.instance_id = k;
    o.box = {10.0F + 10.0F * static_cast<float>(k), 0.75F, -1.0F, 4.0F, 2.0F, 1.5F, 0.0F};
    o.num_points = 30;
    f.objects.push_back(o);
  }
  c.segments.instance.assign(f.points.size(), -1);
  c.segments.cls.assign(f.points.size(), 0);
  for (std::size_t i = 0; i < 30; ++i) {
    c.segments.instance[i] = 5;
    c.segments.cls[i] = kAutoCar;
    c.segments.instance[60 + i] = 8;
    c.segments.cls[60 + i] = kAutoPed;
  }
  return c;
}

TEST(AutoLabelsTest, SegmentsBecomeClustersThatNameNoObjectAndCostNothing) {
  const Case c = make_case();
  const std::vector<io::Frame> frames{c.frame};
  const std::vector<Segments> segs{c.segments};
  const labels::LabelSet set = make_auto_label_set(frames, segs, {});
  ASSERT_EQ(set.frames[0].clusters.size(), 2U);
  EXPECT_EQ(set.frames[0].clusters[0].object, labels::kNoObject);
  EXPECT_EQ(set.frames[0].clusters[1].cls, io::ObjectClass::pedestrian);
  EXPECT_EQ(set.num_objects(), 2U);
  EXPECT_DOUBLE_EQ(labels::annotation_cost(set), 0.0);
  labels::check_fits(frames, set);  // the trainer's check accepts automatic clusters
  const labels::LabelSet back =
      labels::label_set_from_json(labels::label_set_to_json(set), "auto.json");
  EXPECT_EQ(back.frames[0].clusters[0].object, labels::kNoObject);
  EXPECT_EQ(back.frames[0].clusters[0].point_ids, set.frames[0].clusters[0].point_ids);
  EXPECT_DOUBLE_EQ(back.cluster_cost, 0.0);
}

TEST(AutoLabelsTest, CleanUpRemovesFalsePositivesThenAddsMisses) {
  const Case c = make_case();
  const std::vector<io::Frame> frames{c.frame};
  const std::vector<Segments> segs{c.segments};
  AutoLabelConfig config;
  config.clean_up = CleanUp::false_positives;
  const labels::LabelSet e1 = make_auto_label_set(frames, segs, config);
  ASSERT_EQ(e1.frames[0].clusters.size(), 1U);  // the clutter's false mask is gone
  EXPECT_EQ(e1.frames[0].clusters[0].cls, io::ObjectClass::car);
  EXPECT_DOUBLE_EQ(labels::annotation_cost(e1), 0.5 * labels::kClusterCost * 1 / 2);
  config.clean_up = CleanUp::misses;
  const labels::LabelSet e2 = make_auto_label_set(frames, segs, config);
  ASSERT_EQ(e2.frames[0].clusters.size(), 2U);
  EXPECT_EQ(e2.frames[0].clusters[1].object, 1U);  // car 1, drawn by a person
  labels::check_fits(frames, e2);
}

TEST(AutoLabelsTest, ABoxedObjectKeepsItsBoxAndLosesItsAutomaticCluster) {
  const Case c = make_case();
  const std::vector<io::Frame> frames{c.frame};
  const std::vector<Segments> segs{c.segments};
  AutoLabelConfig config;
  config.box_share = 1.0;  // every object a box, as `mixsup labels` would pick
  const labels::LabelSet set = make_auto_label_set(frames, segs, config);
  EXPECT_EQ(set.num_boxes(), 2U);
  ASSERT_EQ(set.frames[0].clusters.size(), 1U);  // only the clutter's false mask remains
  EXPECT_EQ(set.frames[0].clusters[0].cls, io::ObjectClass::pedestrian);
  EXPECT_DOUBLE_EQ(labels::annotation_cost(set), 1.0);
}

}  // namespace
}  // namespace mixsup::autolabel
