#pragma once
// The data model every producer and consumer of LiDAR frames shares: the simulator writes it,
// the KITTI reader fills it, labels, training and evaluation read it. Boxes are in the LiDAR
// frame (docs/design.md "Contracts"); KITTI's camera-frame fields are kept beside them for
// evaluation.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"

namespace mixsup::io {

// KITTI's object types. Car, Pedestrian and Cyclist are the label classes; Van and
// Person_sitting matter to evaluation (they neither count nor penalise); DontCare rows mark
// 2-D regions whose detections are ignored.
enum class ObjectType : std::uint8_t {
  car,
  pedestrian,
  cyclist,
  van,
  truck,
  person_sitting,
  tram,
  misc,
  dont_care,
};

// The classes a detector predicts, in head order.
enum class ObjectClass : std::uint8_t { car = 0, pedestrian = 1, cyclist = 2 };
inline constexpr int kNumObjectClasses = 3;

[[nodiscard]] std::string_view kitti_name(ObjectType type) noexcept;  // "Car", "DontCare", ...
[[nodiscard]] std::optional<ObjectType> parse_object_type(std::string_view kitti_name) noexcept;
[[nodiscard]] std::optional<ObjectClass> label_class(ObjectType type) noexcept;
[[nodiscard]] ObjectType object_type(ObjectClass cls) noexcept;
[[nodiscard]] std::string_view name(ObjectClass cls) noexcept;

// KITTI difficulty (and the synthetic data's equivalent, defined in offline/sim/README.md).
// unknown: fails even the Hard criteria; evaluation ignores such objects.
enum class Difficulty : std::uint8_t { easy = 0, moderate = 1, hard = 2, unknown = 3 };
[[nodiscard]] std::string_view name(Difficulty difficulty) noexcept;

// What a point is, where the data knows it (synthetic data always does, KITTI never).
enum class PointClass : std::uint8_t {
  unknown = 0,
  ground,
  road,
  sidewalk,
  building,
  fence,
  vegetation,
  pole,
  clutter,  // bins, bollards, benches, parked vans and trucks: things that are not label classes
  car,
  pedestrian,
  cyclist,
};
inline constexpr int kNumPointClasses = 12;
[[nodiscard]] std::string_view name(PointClass cls) noexcept;

struct Object {
  ObjectType type = ObjectType::car;
  geometry::Box box{};            // LiDAR frame; unused for DontCare
  std::int32_t instance_id = -1;  // matches Frame::instance where the data has it
  std::int32_t num_points = 0;    // LiDAR points on the object (inside its box for KITTI)
  Difficulty difficulty = Difficulty::unknown;
  // KITTI's label_2 fields. Synthetic data fills them by projecting through its calib.
  float truncation = 0.0F;        // 0 (fully in the image) .. 1
  std::int32_t occlusion = 0;     // 0 visible, 1 partly, 2 largely occluded, 3 unknown
  float alpha = 0.0F;             // observation angle, camera frame
  std::array<float, 4> bbox2d{};  // left, top, right, bottom in image pixels
  float score = 1.0F;             // detection confidence; 1 for ground truth
};

// KITTI calibration (calib/*.txt): camera 2 projection, rectification, LiDAR -> camera.
struct Calib {
  Eigen::Matrix<double, 3, 4> p2 = Eigen::Matrix<double, 3, 4>::Zero();
  Eigen::Matrix3d r0_rect = Eigen::Matrix3d::Identity();
  Eigen::Matrix<double, 3, 4> tr_velo_to_cam = Eigen::Matrix<double, 3, 4>::Zero();
};

struct Frame {
  std::string id;  // the file stem, e.g. "000042"
  std::vector<geometry::Point> points;
  std::vector<std::int32_t> instance;   // per point, -1 for background; empty if unknown
  std::vector<PointClass> point_class;  // per point; empty if unknown
  std::vector<Object> objects;          // every label row, DontCare included
  std::optional<Calib> calib;

  [[nodiscard]] bool has_point_labels() const noexcept {
    return !instance.empty() && instance.size() == points.size() &&
           point_class.size() == points.size();
  }
};

}  // namespace mixsup::io
