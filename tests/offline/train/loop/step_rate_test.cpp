#include "mixsup/train/loop/step_rate.hpp"

#include <gtest/gtest.h>

namespace mixsup::train {
namespace {

TEST(StepRate, ZeroBeforeTwoMarks) {
  StepRate rate;
  EXPECT_EQ(rate.steps_per_s(), 0.0);
  rate.mark(1.0, 10);
  EXPECT_EQ(rate.steps_per_s(), 0.0);
  rate.mark(3.0, 30);
  EXPECT_DOUBLE_EQ(rate.steps_per_s(), 10.0);
}

TEST(StepRate, ForgetsAStallOnceItLeavesTheWindow) {
  StepRate rate;
  rate.mark(0.0, 0);
  rate.mark(1000.0, 10);  // a stall: 10 steps in 1000 s
  for (int k = 1; k <= static_cast<int>(StepRate::kWindow); ++k) {
    rate.mark(1000.0 + k, 10 + 10 * k);  // then 10 steps per second
    if (k < static_cast<int>(StepRate::kWindow)) {
      EXPECT_LT(rate.steps_per_s(), 10.0) << "the stall is still in the window at mark " << k;
    }
  }
  EXPECT_DOUBLE_EQ(rate.steps_per_s(), 10.0);
  // The average since the start would still read (10 + 80) / 1008 steps/s.
}

TEST(StepRate, ZeroWhenNoTimePassed) {
  StepRate rate;
  rate.mark(5.0, 1);
  rate.mark(5.0, 2);
  EXPECT_EQ(rate.steps_per_s(), 0.0);
}

}  // namespace
}  // namespace mixsup::train
