#include "mixsup/eval/average_precision.hpp"

#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace mixsup::eval {
namespace {

TEST(RecallThresholdsTest, TakesEveryScoreWhileRecallStepsAreCoarse) {
  // 4 ground truth: each true positive adds 1/4 recall, more than a 1/40 step.
  EXPECT_EQ(recall_thresholds({0.7, 0.9, 0.8}, 4), (std::vector<double>{0.9, 0.8, 0.7}));
}

TEST(RecallThresholdsTest, SkipsScoresWhoseSuccessorIsNearerTheNextSample) {
  // 80 ground truth, recall steps of 1/80 against samples 1/40 apart: after 0.9 (recall 1/80,
  // sample 0) and 0.8 (2/80 = sample 1/40), the third score's successor hits 2/40 exactly, so
  // the third is skipped; the last score is always kept.
  EXPECT_EQ(recall_thresholds({0.9, 0.8, 0.7, 0.6}, 80), (std::vector<double>{0.9, 0.8, 0.6}));
}

TEST(RecallThresholdsTest, NeverMoreThan41) {
  std::vector<double> scores;
  for (int i = 0; i < 1000; ++i) {
    scores.push_back(i / 1000.0);
  }
  const std::vector<double> t = recall_thresholds(scores, 1000);
  EXPECT_EQ(t.size(), 41U);
  EXPECT_DOUBLE_EQ(t.front(), 0.999);
  EXPECT_DOUBLE_EQ(t.back(), 0.0);
  // Half the ground truth found: about 21 samples (recall 0 .. 20/40).
  scores.resize(500);
  EXPECT_EQ(recall_thresholds(scores, 1000).size(), 21U);
}

TEST(RecallThresholdsTest, RefusesMoreTruePositivesThanGroundTruth) {
  EXPECT_THROW((void)recall_thresholds({0.5, 0.4}, 1), std::invalid_argument);
  EXPECT_TRUE(recall_thresholds({}, 0).empty());
}

TEST(InterpolatePrecisionTest, TakesTheMaximumOverHigherRecall) {
  const PrecisionSamples p = interpolate_precision(std::vector<double>{0.5, 1.0, 0.25, 0.75, 0.1});
  EXPECT_DOUBLE_EQ(p[0], 1.0);
  EXPECT_DOUBLE_EQ(p[1], 1.0);
  EXPECT_DOUBLE_EQ(p[2], 0.75);
  EXPECT_DOUBLE_EQ(p[3], 0.75);
  EXPECT_DOUBLE_EQ(p[4], 0.1);
  EXPECT_DOUBLE_EQ(p[5], 0.0);
  EXPECT_DOUBLE_EQ(p[40], 0.0);
  EXPECT_THROW((void)interpolate_precision(std::vector<double>(42, 1.0)), std::invalid_argument);
}

TEST(AveragePrecisionTest, R40LeavesOutRecallZeroAndR11TakesEveryFourthSample) {
  PrecisionSamples p{};
  p.fill(1.0);
  EXPECT_DOUBLE_EQ(average_precision(p, Interpolation::r40), 100.0);
  EXPECT_DOUBLE_EQ(average_precision(p, Interpolation::r11), 100.0);
  // Precision 1 up to recall 20/40, then 0: R40 counts samples 1..20 (20 of 40), R11 samples
  // 0, 4, ..., 20 (6 of 11).
  p.fill(0.0);
  for (int i = 0; i <= 20; ++i) {
    p[static_cast<std::size_t>(i)] = 1.0;
  }
  EXPECT_DOUBLE_EQ(average_precision(p, Interpolation::r40), 50.0);
  EXPECT_DOUBLE_EQ(average_precision(p, Interpolation::r11), 600.0 / 11.0);
  // Only sample 0: R40 ignores it, R11 counts it.
  p.fill(0.0);
  p[0] = 1.0;
  EXPECT_DOUBLE_EQ(average_precision(p, Interpolation::r40), 0.0);
  EXPECT_DOUBLE_EQ(average_precision(p, Interpolation::r11), 100.0 / 11.0);
}

}  // namespace
}  // namespace mixsup::eval
