#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "mixsup/dds/sample.hpp"
#include "mixsup/dds/types.hpp"

namespace mixsup::dds {
namespace {

// ROS 2 peers (rmw_cyclonedds) match topics by these exact type names.
template <class Msg>
std::string type_name() {
  return TypeSupport<Msg>::descriptor()->m_typename;
}

TEST(DdsTypeNames, AreTheRos2Names) {
  EXPECT_EQ(type_name<builtin_interfaces_msg_dds__Time_>(), "builtin_interfaces::msg::dds_::Time_");
  EXPECT_EQ(type_name<std_msgs_msg_dds__Header_>(), "std_msgs::msg::dds_::Header_");
  EXPECT_EQ(type_name<sensor_msgs_msg_dds__PointField_>(), "sensor_msgs::msg::dds_::PointField_");
  EXPECT_EQ(type_name<sensor_msgs_msg_dds__PointCloud2_>(), "sensor_msgs::msg::dds_::PointCloud2_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__Point_>(), "geometry_msgs::msg::dds_::Point_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__Point32_>(), "geometry_msgs::msg::dds_::Point32_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__Quaternion_>(),
            "geometry_msgs::msg::dds_::Quaternion_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__Pose_>(), "geometry_msgs::msg::dds_::Pose_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__PoseWithCovariance_>(),
            "geometry_msgs::msg::dds_::PoseWithCovariance_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__Vector3_>(), "geometry_msgs::msg::dds_::Vector3_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__Twist_>(), "geometry_msgs::msg::dds_::Twist_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__TwistWithCovariance_>(),
            "geometry_msgs::msg::dds_::TwistWithCovariance_");
  EXPECT_EQ(type_name<geometry_msgs_msg_dds__Polygon_>(), "geometry_msgs::msg::dds_::Polygon_");
  EXPECT_EQ(type_name<autoware_perception_msgs_msg_dds__ObjectClassification_>(),
            "autoware_perception_msgs::msg::dds_::ObjectClassification_");
  EXPECT_EQ(type_name<autoware_perception_msgs_msg_dds__DetectedObjectKinematics_>(),
            "autoware_perception_msgs::msg::dds_::DetectedObjectKinematics_");
  EXPECT_EQ(type_name<autoware_perception_msgs_msg_dds__Shape_>(),
            "autoware_perception_msgs::msg::dds_::Shape_");
  EXPECT_EQ(type_name<autoware_perception_msgs_msg_dds__DetectedObject_>(),
            "autoware_perception_msgs::msg::dds_::DetectedObject_");
  EXPECT_EQ(type_name<autoware_perception_msgs_msg_dds__DetectedObjects_>(),
            "autoware_perception_msgs::msg::dds_::DetectedObjects_");
  EXPECT_EQ(type_name<mixsup_msgs_msg_dds__NodeStatus_>(), "mixsup_msgs::msg::dds_::NodeStatus_");
  EXPECT_EQ(type_name<diagnostic_msgs_msg_dds__DiagnosticArray_>(),
            "diagnostic_msgs::msg::dds_::DiagnosticArray_");
  EXPECT_EQ(type_name<diagnostic_msgs_msg_dds__DiagnosticStatus_>(),
            "diagnostic_msgs::msg::dds_::DiagnosticStatus_");
  EXPECT_EQ(type_name<diagnostic_msgs_msg_dds__KeyValue_>(),
            "diagnostic_msgs::msg::dds_::KeyValue_");
}

TEST(DdsTypeNames, TypesAreKeyless) {
  // ROS 2 topics have one instance: a key would make Cyclone keep one history per key value.
  EXPECT_EQ(TypeSupport<sensor_msgs_msg_dds__PointCloud2_>::descriptor()->m_nkeys, 0U);
  EXPECT_EQ(TypeSupport<autoware_perception_msgs_msg_dds__DetectedObjects_>::descriptor()->m_nkeys,
            0U);
  EXPECT_EQ(TypeSupport<mixsup_msgs_msg_dds__NodeStatus_>::descriptor()->m_nkeys, 0U);
  EXPECT_EQ(TypeSupport<diagnostic_msgs_msg_dds__DiagnosticArray_>::descriptor()->m_nkeys, 0U);
}

TEST(DdsTypeNames, DescriptorSizeIsTheCStruct) {
  EXPECT_EQ(TypeSupport<sensor_msgs_msg_dds__PointCloud2_>::descriptor()->m_size,
            sizeof(sensor_msgs_msg_dds__PointCloud2_));
  EXPECT_EQ(TypeSupport<autoware_perception_msgs_msg_dds__DetectedObjects_>::descriptor()->m_size,
            sizeof(autoware_perception_msgs_msg_dds__DetectedObjects_));
}

TEST(DdsSample, StartsZeroedAndMoves) {
  Sample<sensor_msgs_msg_dds__PointCloud2_> a;
  EXPECT_EQ(a->data._buffer, nullptr);
  EXPECT_EQ(a->width, 0U);
  reserve(a->data, 100);
  const std::uint8_t* buffer = a->data._buffer;
  EXPECT_EQ(a->data._maximum, 100U);
  EXPECT_TRUE(a->data._release);
  Sample<sensor_msgs_msg_dds__PointCloud2_> b = std::move(a);
  EXPECT_EQ(b->data._buffer, buffer);
  reserve(b->data, 50);  // never shrinks
  EXPECT_EQ(b->data._buffer, buffer);
  EXPECT_EQ(b->data._maximum, 100U);
}

TEST(DdsSample, CopyStringTruncatesAndSays) {
  char* s = nullptr;
  reserve_string(s, 4);
  EXPECT_EQ(std::strlen(s), 3U);  // the placeholder that makes Cyclone reuse the buffer
  EXPECT_TRUE(copy_string(s, 4, "abc"));
  EXPECT_STREQ(s, "abc");
  EXPECT_FALSE(copy_string(s, 4, "abcd"));
  EXPECT_STREQ(s, "abc");
  EXPECT_TRUE(copy_string(s, 4, nullptr));
  EXPECT_STREQ(s, "");
  dds_free(s);
}

}  // namespace
}  // namespace mixsup::dds
