#include "mixsup/io/frame.hpp"

#include <set>
#include <string>

#include <gtest/gtest.h>

namespace mixsup::io {
namespace {

constexpr ObjectType kAllTypes[] = {
    ObjectType::car,  ObjectType::pedestrian, ObjectType::cyclist,
    ObjectType::van,  ObjectType::truck,      ObjectType::person_sitting,
    ObjectType::tram, ObjectType::misc,       ObjectType::dont_care,
};

TEST(FrameNamesTest, EveryObjectTypeRoundTripsThroughItsKittiName) {
  std::set<std::string> seen;
  for (const ObjectType t : kAllTypes) {
    const std::string_view n = kitti_name(t);
    EXPECT_NE(n, "Unknown");
    EXPECT_TRUE(seen.emplace(n).second) << "duplicate name " << n;
    const std::optional<ObjectType> back = parse_object_type(n);
    ASSERT_TRUE(back.has_value()) << n;
    EXPECT_EQ(*back, t);
  }
  EXPECT_EQ(kitti_name(ObjectType::person_sitting), "Person_sitting");
  EXPECT_EQ(kitti_name(ObjectType::dont_care), "DontCare");
}

TEST(FrameNamesTest, ParsingIsExactAndCaseSensitive) {
  EXPECT_FALSE(parse_object_type("car").has_value());
  EXPECT_FALSE(parse_object_type("Car ").has_value());
  EXPECT_FALSE(parse_object_type("").has_value());
  EXPECT_FALSE(parse_object_type("Bus").has_value());
  EXPECT_EQ(parse_object_type("Cyclist"), ObjectType::cyclist);
}

TEST(FrameNamesTest, LabelClassesAreCarPedestrianCyclistInHeadOrder) {
  EXPECT_EQ(label_class(ObjectType::car), ObjectClass::car);
  EXPECT_EQ(label_class(ObjectType::pedestrian), ObjectClass::pedestrian);
  EXPECT_EQ(label_class(ObjectType::cyclist), ObjectClass::cyclist);
  for (const ObjectType t : {ObjectType::van, ObjectType::truck, ObjectType::person_sitting,
                             ObjectType::tram, ObjectType::misc, ObjectType::dont_care}) {
    EXPECT_FALSE(label_class(t).has_value()) << kitti_name(t);
  }
  for (int c = 0; c < kNumObjectClasses; ++c) {
    const auto cls = static_cast<ObjectClass>(c);
    EXPECT_EQ(label_class(object_type(cls)), cls);
  }
  EXPECT_EQ(static_cast<int>(ObjectClass::car), 0);
  EXPECT_EQ(static_cast<int>(ObjectClass::cyclist), 2);
  EXPECT_EQ(name(ObjectClass::pedestrian), "Pedestrian");
}

TEST(FrameNamesTest, DifficultyAndPointClassNames) {
  EXPECT_EQ(name(Difficulty::easy), "Easy");
  EXPECT_EQ(name(Difficulty::moderate), "Moderate");
  EXPECT_EQ(name(Difficulty::hard), "Hard");
  EXPECT_EQ(name(Difficulty::unknown), "Unknown");
  std::set<std::string> seen;
  for (int c = 0; c < kNumPointClasses; ++c) {
    EXPECT_TRUE(seen.emplace(name(static_cast<PointClass>(c))).second) << c;
  }
  EXPECT_EQ(name(PointClass::vegetation), "vegetation");
  EXPECT_EQ(name(PointClass::cyclist), "cyclist");
  EXPECT_EQ(name(static_cast<PointClass>(kNumPointClasses)), "unknown");
}

TEST(FrameTest, PointLabelsCountOnlyWhenBothVectorsMatchThePoints) {
  Frame f;
  f.points.resize(3);
  EXPECT_FALSE(f.has_point_labels());
  f.instance.assign(3, -1);
  EXPECT_FALSE(f.has_point_labels());
  f.point_class.assign(2, PointClass::road);
  EXPECT_FALSE(f.has_point_labels());
  f.point_class.assign(3, PointClass::road);
  EXPECT_TRUE(f.has_point_labels());
}

}  // namespace
}  // namespace mixsup::io
