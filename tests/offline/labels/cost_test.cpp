#include <gtest/gtest.h>

#include "mixsup/labels/label_set.hpp"

#include "frames.hpp"

namespace mixsup::labels {
namespace {

TEST(CostTest, Formula) {
  EXPECT_DOUBLE_EQ(annotation_cost(100, 900, 1000), (100.0 + 0.14 * 900.0) / 1000.0);  // 0.226
  EXPECT_DOUBLE_EQ(annotation_cost(10, 990, 1000), 0.14860);
  EXPECT_DOUBLE_EQ(annotation_cost(1000, 0, 1000), 1.0);
  EXPECT_DOUBLE_EQ(annotation_cost(0, 1000, 1000), 0.14);
  EXPECT_DOUBLE_EQ(annotation_cost(100, 0, 1000), 0.1);  // the 10 %-frames baseline
  EXPECT_DOUBLE_EQ(annotation_cost(0, 0, 0), 0.0);
}

TEST(CostTest, OfLabelSets) {
  const auto frames = testing::make_dataset(100, 10, {3, 2, 1}, 4);  // 1000 objects
  LabelConfig cfg;
  cfg.mode = BudgetMode::all_boxes;
  EXPECT_DOUBLE_EQ(annotation_cost(make_label_set(frames, cfg)), 1.0);
  cfg.mode = BudgetMode::all_clusters;
  EXPECT_DOUBLE_EQ(annotation_cost(make_label_set(frames, cfg)), 0.14);
  cfg.mode = BudgetMode::box_share;
  cfg.share = 0.1;
  const LabelSet set = make_label_set(frames, cfg);
  ASSERT_EQ(set.num_boxes(), 100U);
  ASSERT_EQ(set.num_clusters(), 900U);
  EXPECT_DOUBLE_EQ(annotation_cost(set), 0.226);
  cfg.mode = BudgetMode::frame_share;
  EXPECT_DOUBLE_EQ(annotation_cost(make_label_set(frames, cfg)), 0.1);
}

}  // namespace
}  // namespace mixsup::labels
