#include "mixsup/dds/detections.hpp"

#include <cmath>
#include <cstring>

#include "mixsup/dds/sample.hpp"
#include "mixsup/dds/time.hpp"
#include "mixsup/geometry/box.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::dds {

std::uint8_t autoware_label(std::int32_t cls) noexcept {
  switch (cls) {
    case static_cast<std::int32_t>(io::ObjectClass::car):
      return object_label::kCar;
    case static_cast<std::int32_t>(io::ObjectClass::pedestrian):
      return object_label::kPedestrian;
    case static_cast<std::int32_t>(io::ObjectClass::cyclist):
      return object_label::kBicycle;
    default:
      return object_label::kUnknown;
  }
}

std::int32_t mixsup_class(std::uint8_t label) noexcept {
  switch (label) {
    case object_label::kCar:
      return static_cast<std::int32_t>(io::ObjectClass::car);
    case object_label::kPedestrian:
      return static_cast<std::int32_t>(io::ObjectClass::pedestrian);
    case object_label::kBicycle:
      return static_cast<std::int32_t>(io::ObjectClass::cyclist);
    default:
      return -1;
  }
}

void reserve_detected_objects(autoware_perception_msgs_msg_dds__DetectedObjects_& msg,
                              std::uint32_t max_objects) {
  dds_sample_free(&msg,
                  TypeSupport<autoware_perception_msgs_msg_dds__DetectedObjects_>::descriptor(),
                  DDS_FREE_CONTENTS);
  std::memset(&msg, 0, sizeof(msg));
  reserve_string(msg.header.frame_id, kFrameIdCapacity);
  reserve(msg.objects, max_objects);
  for (std::uint32_t i = 0; i < max_objects; ++i) {
    reserve(msg.objects._buffer[i].classification, 1);
  }
}

std::size_t fill_detected_objects(std::span<const detectors::Detection> dets, std::int64_t stamp_ns,
                                  const char* frame_id,
                                  autoware_perception_msgs_msg_dds__DetectedObjects_& msg,
                                  bool heading_sign_known) noexcept {
  from_ns(stamp_ns, msg.header.stamp);
  (void)copy_string(msg.header.frame_id, kFrameIdCapacity, frame_id);
  const std::size_t capacity = msg.objects._buffer == nullptr ? 0 : msg.objects._maximum;
  const std::size_t n = dets.size() < capacity ? dets.size() : capacity;
  for (std::size_t i = 0; i < n; ++i) {
    const detectors::Detection& det = dets[i];
    autoware_perception_msgs_msg_dds__DetectedObject_& obj = msg.objects._buffer[i];
    obj.existence_probability = det.score;
    const bool has_slot = obj.classification._buffer != nullptr && obj.classification._maximum >= 1;
    if (has_slot) {
      obj.classification._buffer[0].label = autoware_label(det.cls);
      obj.classification._buffer[0].probability = det.score;
    }
    obj.classification._length = has_slot ? 1 : 0;

    autoware_perception_msgs_msg_dds__DetectedObjectKinematics_& kin = obj.kinematics;
    std::memset(&kin, 0, sizeof(kin));  // no pointers inside: covariances and twist to zero
    geometry_msgs_msg_dds__Pose_& pose = kin.pose_with_covariance.pose;
    pose.position.x = double{det.box.x};
    pose.position.y = double{det.box.y};
    pose.position.z = double{det.box.z};
    const double half_yaw = 0.5 * double{det.box.yaw};
    pose.orientation.x = 0.0;
    pose.orientation.y = 0.0;
    pose.orientation.z = std::sin(half_yaw);
    pose.orientation.w = std::cos(half_yaw);
    kin.has_position_covariance = false;
    // Without a direction output SIGN_UNKNOWN, as Autoware's own CenterPoint node reports:
    // sin/cos of the heading alone leave front and back of a box alike in a point cloud and
    // 180-degree flips common, so the tracker should settle the sign from motion.
    kin.orientation_availability = heading_sign_known ? orientation_availability::kAvailable
                                                      : orientation_availability::kSignUnknown;
    kin.has_twist = false;
    kin.has_twist_covariance = false;

    obj.shape.type = shape_type::kBoundingBox;
    obj.shape.footprint.points._length = 0;
    obj.shape.dimensions.x = double{det.box.l};
    obj.shape.dimensions.y = double{det.box.w};
    obj.shape.dimensions.z = double{det.box.h};
  }
  msg.objects._length = static_cast<std::uint32_t>(n);
  return n;
}

std::size_t read_detected_objects(const autoware_perception_msgs_msg_dds__DetectedObjects_& msg,
                                  std::span<detectors::Detection> out) noexcept {
  const std::size_t available = msg.objects._buffer == nullptr ? 0 : msg.objects._length;
  const std::size_t n = available < out.size() ? available : out.size();
  for (std::size_t i = 0; i < n; ++i) {
    const autoware_perception_msgs_msg_dds__DetectedObject_& obj = msg.objects._buffer[i];
    detectors::Detection& det = out[i];
    det.score = obj.existence_probability;
    det.cls = -1;
    float best = -1.0F;
    const std::size_t n_cls =
        obj.classification._buffer == nullptr ? 0 : obj.classification._length;
    for (std::size_t c = 0; c < n_cls; ++c) {
      const auto& classification = obj.classification._buffer[c];
      if (classification.probability > best) {
        best = classification.probability;
        det.cls = mixsup_class(classification.label);
      }
    }
    const geometry_msgs_msg_dds__Pose_& pose = obj.kinematics.pose_with_covariance.pose;
    det.box.x = static_cast<float>(pose.position.x);
    det.box.y = static_cast<float>(pose.position.y);
    det.box.z = static_cast<float>(pose.position.z);
    det.box.l = static_cast<float>(obj.shape.dimensions.x);
    det.box.w = static_cast<float>(obj.shape.dimensions.y);
    det.box.h = static_cast<float>(obj.shape.dimensions.z);
    const double yaw = 2.0 * std::atan2(pose.orientation.z, pose.orientation.w);
    det.box.yaw = geometry::normalize_yaw(static_cast<float>(yaw));
  }
  return n;
}

}  // namespace mixsup::dds
