#include "mixsup/kitti/difficulty.hpp"

#include <gtest/gtest.h>

namespace mixsup::kitti {
namespace {

using io::Difficulty;

io::Object object(float height, int occlusion, float truncation) {
  io::Object o;
  o.type = io::ObjectType::car;
  o.bbox2d = {100.0F, 150.0F, 180.0F, 150.0F + height};
  o.occlusion = occlusion;
  o.truncation = truncation;
  return o;
}

TEST(DifficultyTest, HeightLimitsAreExclusiveAsInTheDevkit) {
  EXPECT_EQ(kitti_difficulty(object(40.5F, 0, 0.0F)), Difficulty::easy);
  EXPECT_EQ(kitti_difficulty(object(40.0F, 0, 0.0F)), Difficulty::moderate);
  EXPECT_EQ(kitti_difficulty(object(25.5F, 0, 0.0F)), Difficulty::moderate);
  EXPECT_EQ(kitti_difficulty(object(25.0F, 0, 0.0F)), Difficulty::unknown);
  EXPECT_EQ(kitti_difficulty(object(10.0F, 0, 0.0F)), Difficulty::unknown);
}

TEST(DifficultyTest, OcclusionLimits) {
  EXPECT_EQ(kitti_difficulty(object(100.0F, 0, 0.0F)), Difficulty::easy);
  EXPECT_EQ(kitti_difficulty(object(100.0F, 1, 0.0F)), Difficulty::moderate);
  EXPECT_EQ(kitti_difficulty(object(100.0F, 2, 0.0F)), Difficulty::hard);
  EXPECT_EQ(kitti_difficulty(object(100.0F, 3, 0.0F)), Difficulty::unknown);
  EXPECT_EQ(kitti_difficulty(object(30.0F, 1, 0.0F)), Difficulty::moderate);
  EXPECT_EQ(kitti_difficulty(object(30.0F, 2, 0.0F)), Difficulty::hard);
}

TEST(DifficultyTest, TruncationLimitsAreInclusiveAtTheLabelsOwnSpelling) {
  // A label's "0.15" reads as the float 0.15F, which is a hair above 0.15: it is still Easy.
  EXPECT_EQ(kitti_difficulty(object(100.0F, 0, 0.15F)), Difficulty::easy);
  EXPECT_EQ(kitti_difficulty(object(100.0F, 0, 0.151F)), Difficulty::moderate);
  EXPECT_EQ(kitti_difficulty(object(100.0F, 0, 0.30F)), Difficulty::moderate);
  EXPECT_EQ(kitti_difficulty(object(100.0F, 0, 0.301F)), Difficulty::hard);
  EXPECT_EQ(kitti_difficulty(object(100.0F, 0, 0.50F)), Difficulty::hard);
  EXPECT_EQ(kitti_difficulty(object(100.0F, 0, 0.501F)), Difficulty::unknown);
}

TEST(DifficultyTest, TheHardestOfTheThreeCriteriaDecides) {
  EXPECT_EQ(kitti_difficulty(object(30.0F, 0, 0.0F)), Difficulty::moderate);  // height
  EXPECT_EQ(kitti_difficulty(object(100.0F, 2, 0.1F)), Difficulty::hard);     // occlusion
  EXPECT_EQ(kitti_difficulty(object(100.0F, 0, 0.4F)), Difficulty::hard);     // truncation
  EXPECT_EQ(kitti_difficulty(object(30.0F, 1, 0.45F)), Difficulty::hard);
  EXPECT_EQ(kitti_difficulty(object(20.0F, 0, 0.0F)), Difficulty::unknown);
}

TEST(DifficultyTest, DontCareIsNeverRated) {
  io::Object o = object(100.0F, 0, 0.0F);
  o.type = io::ObjectType::dont_care;
  EXPECT_EQ(kitti_difficulty(o), Difficulty::unknown);
}

}  // namespace
}  // namespace mixsup::kitti
