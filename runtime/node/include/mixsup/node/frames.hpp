#pragma once
// The frames a node accepts clouds in, and how each maps into the model's frame.
//
// A sensor's mount is a static transform from its frame to the vehicle frame (x, y, z in
// metres; roll, pitch, yaw in radians, ROS's fixed-axis convention: R = Rz(yaw) Ry(pitch)
// Rx(roll)). The model's frame is a level sensor frame `mount_height` above the road
// (detectors::SensorFrame), so vehicle -> model is z - mount_height, and a cloud in a sensor
// frame goes sensor -> vehicle -> model in one transform, composed in double at start-up. A
// cloud in the vehicle frame itself (ground at z = 0) is accepted too. Boxes go back to the
// vehicle frame by z + mount_height (the model's frame is level and aligned with the vehicle's).

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "mixsup/dds/point_cloud.hpp"

namespace mixsup::node {

struct SensorMount {
  std::string frame_id;
  double x = 0.0, y = 0.0, z = 0.0, roll = 0.0, pitch = 0.0, yaw = 0.0;
};

// "FRAME X Y Z ROLL PITCH YAW" (whitespace-separated) -> out. Empty on success, else what is
// wrong with the text.
[[nodiscard]] std::string parse_mount(std::string_view text, SensorMount& out);

// The transform taking points of `mount`'s frame into the model's frame. Marked identity when
// it moves no point by more than a micrometre over 1 km (then points are copied unchanged).
[[nodiscard]] dds::PointTransform sensor_to_model(const SensorMount& mount,
                                                  double model_mount_height);

// Boxes from the model's frame into a published frame: the centre by a rigid transform, the
// yaw by an offset (boxes stay upright: a mount's roll and pitch move the centre exactly, the
// heading only by the mount's yaw).
struct BoxTransform {
  dds::PointTransform center;
  float yaw = 0.0F;
  bool identity = true;
};

// Into the vehicle frame (mount == nullptr: z + model_mount_height) or into a sensor's frame
// (the inverse of its mount after that). Identity, as sensor_to_model, when nothing moves.
[[nodiscard]] BoxTransform model_to_frame(const SensorMount* mount, double model_mount_height);

// Up to kMaxFrames frame names with their transforms; find() compares names without
// allocating (the reader calls it once per cloud).
class FrameTable {
 public:
  static constexpr std::size_t kMaxFrames = 16;
  static constexpr std::size_t kMaxName = 63;

  // Start-up. Empty on success, else the problem (a duplicate, too many, a name too long).
  [[nodiscard]] std::string add(std::string_view frame_id, const dds::PointTransform& transform);
  // The transform of `frame_id` (NUL-terminated), or nullptr when no entry has that name.
  [[nodiscard]] const dds::PointTransform* find(const char* frame_id) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] std::string_view name(std::size_t i) const noexcept { return names_[i].data(); }

 private:
  std::array<std::array<char, kMaxName + 1>, kMaxFrames> names_{};
  std::array<dds::PointTransform, kMaxFrames> transforms_{};
  std::size_t count_ = 0;
};

}  // namespace mixsup::node
