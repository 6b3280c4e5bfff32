#include "mixsup/eval/operating_points.hpp"

#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace mixsup::eval {
namespace {

io::Object op_object(io::ObjectType type, float x, float y, float score = 1.0F,
                     io::Difficulty difficulty = io::Difficulty::moderate) {
  io::Object o;
  o.type = type;
  o.box = {x, y, -1.0F, 4.0F, 1.6F, 1.5F, 0.0F};
  o.score = score;
  o.difficulty = difficulty;
  return o;
}

TEST(OperatingPointsTest, CountsMatchesMissesIgnoredAndFalsePositivesPerThreshold) {
  using T = io::ObjectType;
  const std::vector<io::Object> truth{op_object(T::car, 10, 0), op_object(T::car, 20, 5),
                                      op_object(T::van, 30, -5),
                                      op_object(T::car, 40, 0, 1.0F, io::Difficulty::unknown)};
  const std::vector<io::Object> dets{
      op_object(T::car, 10.2F, 0, 0.9F),   // the first car
      op_object(T::car, 30, -5, 0.8F),     // the van: ignored
      op_object(T::car, 40, 0.1F, 0.6F),   // the unknown car: ignored
      op_object(T::car, 0, 15, 0.4F),      // nothing there
      op_object(T::car, 10, 0.1F, 0.35F),  // the first car again: taken
      op_object(T::pedestrian, 20, 5, 0.7F)};
  const std::vector<FrameObjects> frames{{truth, dets}};
  const OperatingPoints p = operating_points(frames, {{0.3F, 0.5F}, 0.5F});
  const ClassAtScore& car_low = p.at[0][0];
  EXPECT_EQ(car_low.ground_truth, 2U);
  EXPECT_EQ(car_low.true_positives, 1U);
  EXPECT_EQ(car_low.false_positives, 2U);
  EXPECT_EQ(car_low.ignored, 2U);
  EXPECT_DOUBLE_EQ(car_low.recall(), 0.5);
  EXPECT_DOUBLE_EQ(car_low.precision(), 1.0 / 3.0);
  const ClassAtScore& car_high = p.at[0][1];
  EXPECT_EQ(car_high.true_positives, 1U);
  EXPECT_EQ(car_high.false_positives, 0U);
  EXPECT_EQ(car_high.ignored, 2U);
  EXPECT_DOUBLE_EQ(car_high.precision(), 1.0);
  const ClassAtScore& ped = p.at[1][0];
  EXPECT_EQ(ped.ground_truth, 0U);
  EXPECT_EQ(ped.false_positives, 1U);  // a pedestrian on a car is no pedestrian
  EXPECT_DOUBLE_EQ(p.false_positives_per_frame(0), 3.0);
  EXPECT_DOUBLE_EQ(p.false_positives_per_frame(1), 1.0);
  const std::string table = format_operating_points(p);
  EXPECT_NE(table.find("| Car | 0.30 | 2 | 1 | 2 | 50.0 % | 33.3 % | 2.00 |"), std::string::npos)
      << table;
}

TEST(OperatingPointsTest, ValidGroundTruthWinsOverAnIgnoredOneThatOverlapsMore) {
  using T = io::ObjectType;
  const std::vector<io::Object> truth{op_object(T::van, 10, 0), op_object(T::car, 11, 0)};
  const std::vector<io::Object> dets{op_object(T::car, 10.2F, 0, 0.9F)};
  const std::vector<FrameObjects> frames{{truth, dets}};
  const OperatingPoints p = operating_points(frames);
  EXPECT_EQ(p.at[0][0].true_positives, 1U);
  EXPECT_EQ(p.at[0][0].ignored, 0U);
}

TEST(OperatingPointsTest, BadConfigurationsAreRefused) {
  const std::vector<FrameObjects> none;
  EXPECT_THROW((void)operating_points(none, {{}, 0.5F}), std::invalid_argument);
  EXPECT_THROW((void)operating_points(none, {{1.5F}, 0.5F}), std::invalid_argument);
  EXPECT_THROW((void)operating_points(none, {{0.5F}, 0.0F}), std::invalid_argument);
  EXPECT_NO_THROW((void)operating_points(none, {{0.5F}, 1.0F}));
}

}  // namespace
}  // namespace mixsup::eval
