#pragma once
// mixsup detections <-> autoware_perception_msgs/DetectedObjects. Allocation-free both ways:
// the message is prepared once by reserve_detected_objects, and the reader's message is one
// Cyclone deserialised into.

#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/dds/types.hpp"
#include "mixsup/detectors/decode.hpp"

namespace mixsup::dds {

// Autoware's label for a mixsup class (io::ObjectClass): car -> CAR, pedestrian ->
// PEDESTRIAN, cyclist -> BICYCLE, anything else -> UNKNOWN.
[[nodiscard]] std::uint8_t autoware_label(std::int32_t cls) noexcept;
// The inverse; -1 for labels mixsup does not predict.
[[nodiscard]] std::int32_t mixsup_class(std::uint8_t label) noexcept;

// Prepares msg (whatever it held is freed) for up to max_objects objects, each with one
// classification slot, and a frame_id buffer of kFrameIdCapacity bytes. Start-up code.
void reserve_detected_objects(autoware_perception_msgs_msg_dds__DetectedObjects_& msg,
                              std::uint32_t max_objects);

// One object per detection, up to the message's capacity; returns how many were written.
// existence_probability = classification probability = score; pose = box centre and yaw
// about +z; shape BOUNDING_BOX with dimensions (l, w, h); no covariance, no twist.
// orientation_availability: AVAILABLE when `heading_sign_known` (a model with a direction
// output), else SIGN_UNKNOWN.
std::size_t fill_detected_objects(std::span<const detectors::Detection> dets, std::int64_t stamp_ns,
                                  const char* frame_id,
                                  autoware_perception_msgs_msg_dds__DetectedObjects_& msg,
                                  bool heading_sign_known = false) noexcept;

// Back to detections (up to out.size(); returns how many were written): score =
// existence_probability, class = the most probable classification (-1 when it has none or
// an unknown label), yaw = 2 atan2(q.z, q.w) wrapped to (-pi, pi] (a quaternion with x or y
// components is taken for its rotation about +z only).
[[nodiscard]] std::size_t read_detected_objects(
    const autoware_perception_msgs_msg_dds__DetectedObjects_& msg,
    std::span<detectors::Detection> out) noexcept;

}  // namespace mixsup::dds
