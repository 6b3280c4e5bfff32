#pragma once
// The wire types, as idlc generates them from io/dds/idl (C structs named after the ROS 2
// types: sensor_msgs::msg::dds_::PointCloud2_ is sensor_msgs_msg_dds__PointCloud2_), the
// constants ROS 2 keeps beside them (constants never travel on the wire), and TypeSupport,
// which names each type's topic descriptor.

#include <cstdint>

#include "autoware_perception_msgs.h"
#include "builtin_interfaces.h"
#include "diagnostic_msgs.h"
#include "geometry_msgs.h"
#include "mixsup_msgs.h"
#include "sensor_msgs.h"
#include "std_msgs.h"

namespace mixsup::dds {

// sensor_msgs/PointField datatype.
namespace point_field {
inline constexpr std::uint8_t kInt8 = 1;
inline constexpr std::uint8_t kUint8 = 2;
inline constexpr std::uint8_t kInt16 = 3;
inline constexpr std::uint8_t kUint16 = 4;
inline constexpr std::uint8_t kInt32 = 5;
inline constexpr std::uint8_t kUint32 = 6;
inline constexpr std::uint8_t kFloat32 = 7;
inline constexpr std::uint8_t kFloat64 = 8;
}  // namespace point_field

// autoware_perception_msgs/ObjectClassification label.
namespace object_label {
inline constexpr std::uint8_t kUnknown = 0;
inline constexpr std::uint8_t kCar = 1;
inline constexpr std::uint8_t kTruck = 2;
inline constexpr std::uint8_t kBus = 3;
inline constexpr std::uint8_t kTrailer = 4;
inline constexpr std::uint8_t kMotorcycle = 5;
inline constexpr std::uint8_t kBicycle = 6;
inline constexpr std::uint8_t kPedestrian = 7;
}  // namespace object_label

// autoware_perception_msgs/DetectedObjectKinematics orientation_availability.
namespace orientation_availability {
inline constexpr std::uint8_t kUnavailable = 0;
inline constexpr std::uint8_t kSignUnknown = 1;
inline constexpr std::uint8_t kAvailable = 2;
}  // namespace orientation_availability

// autoware_perception_msgs/Shape type.
namespace shape_type {
inline constexpr std::uint8_t kBoundingBox = 0;
inline constexpr std::uint8_t kCylinder = 1;
inline constexpr std::uint8_t kPolygon = 2;
}  // namespace shape_type

// diagnostic_msgs/DiagnosticStatus's level constants.
namespace diagnostic_level {
inline constexpr std::uint8_t kOk = 0;
inline constexpr std::uint8_t kWarn = 1;
inline constexpr std::uint8_t kError = 2;
inline constexpr std::uint8_t kStale = 3;
}  // namespace diagnostic_level

using TimeMsg = builtin_interfaces_msg_dds__Time_;
using HeaderMsg = std_msgs_msg_dds__Header_;
using PointFieldMsg = sensor_msgs_msg_dds__PointField_;
using PointCloud2Msg = sensor_msgs_msg_dds__PointCloud2_;
using DetectedObjectMsg = autoware_perception_msgs_msg_dds__DetectedObject_;
using DetectedObjectsMsg = autoware_perception_msgs_msg_dds__DetectedObjects_;
using NodeStatusMsg = mixsup_msgs_msg_dds__NodeStatus_;
using KeyValueMsg = diagnostic_msgs_msg_dds__KeyValue_;
using DiagnosticStatusMsg = diagnostic_msgs_msg_dds__DiagnosticStatus_;
using DiagnosticArrayMsg = diagnostic_msgs_msg_dds__DiagnosticArray_;

// TypeSupport<Msg>::descriptor(): the topic descriptor idlc generated for Msg.
template <class Msg>
struct TypeSupport;

#define MIXSUP_DDS_TYPE_SUPPORT(type)                                                   \
  template <>                                                                           \
  struct TypeSupport<type> {                                                            \
    static const dds_topic_descriptor_t* descriptor() noexcept { return &type##_desc; } \
  }

MIXSUP_DDS_TYPE_SUPPORT(builtin_interfaces_msg_dds__Time_);
MIXSUP_DDS_TYPE_SUPPORT(std_msgs_msg_dds__Header_);
MIXSUP_DDS_TYPE_SUPPORT(sensor_msgs_msg_dds__PointField_);
MIXSUP_DDS_TYPE_SUPPORT(sensor_msgs_msg_dds__PointCloud2_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__Point_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__Point32_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__Quaternion_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__Pose_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__PoseWithCovariance_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__Vector3_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__Twist_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__TwistWithCovariance_);
MIXSUP_DDS_TYPE_SUPPORT(geometry_msgs_msg_dds__Polygon_);
MIXSUP_DDS_TYPE_SUPPORT(autoware_perception_msgs_msg_dds__ObjectClassification_);
MIXSUP_DDS_TYPE_SUPPORT(autoware_perception_msgs_msg_dds__DetectedObjectKinematics_);
MIXSUP_DDS_TYPE_SUPPORT(autoware_perception_msgs_msg_dds__Shape_);
MIXSUP_DDS_TYPE_SUPPORT(autoware_perception_msgs_msg_dds__DetectedObject_);
MIXSUP_DDS_TYPE_SUPPORT(autoware_perception_msgs_msg_dds__DetectedObjects_);
MIXSUP_DDS_TYPE_SUPPORT(mixsup_msgs_msg_dds__NodeStatus_);
MIXSUP_DDS_TYPE_SUPPORT(diagnostic_msgs_msg_dds__KeyValue_);
MIXSUP_DDS_TYPE_SUPPORT(diagnostic_msgs_msg_dds__DiagnosticStatus_);
MIXSUP_DDS_TYPE_SUPPORT(diagnostic_msgs_msg_dds__DiagnosticArray_);

#undef MIXSUP_DDS_TYPE_SUPPORT

}  // namespace mixsup::dds
