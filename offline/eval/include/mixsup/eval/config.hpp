#pragma once
// What an evaluation measures and which of KITTI's rules it applies. The rules follow the
// official devkit (evaluate_object.cpp); the two presets select them for real KITTI data and
// for mixsup's synthetic data, whose 2-D boxes are projections of a 360-degree world.

#include <array>
#include <cstdint>
#include <string_view>

#include "mixsup/io/frame.hpp"

namespace mixsup::eval {

enum class Metric : std::uint8_t { box3d = 0, bev = 1 };
inline constexpr int kNumMetrics = 2;
[[nodiscard]] std::string_view name(Metric metric) noexcept;  // "3D", "BEV"

enum class Interpolation : std::uint8_t { r40 = 0, r11 = 1 };
[[nodiscard]] std::string_view name(Interpolation interpolation) noexcept;  // "R40", "R11"

// The levels an evaluation reports. Cumulative, as KITTI: Moderate counts Easy objects too.
inline constexpr std::array<io::Difficulty, 3> kLevels{
    io::Difficulty::easy, io::Difficulty::moderate, io::Difficulty::hard};

// Minimum IoU of a true positive, per metric and class (index io::ObjectClass). A match needs
// IoU strictly above it, as in the devkit.
struct IouThresholds {
  std::array<double, io::kNumObjectClasses> box3d{};
  std::array<double, io::kNumObjectClasses> bev{};
  [[nodiscard]] double at(Metric metric, io::ObjectClass cls) const noexcept;
};
// KITTI's leaderboard: Car 0.7, Pedestrian 0.5, Cyclist 0.5 for 3D and BEV.
[[nodiscard]] IouThresholds strict_thresholds() noexcept;
// The "loose" set that papers report beside it: Car 0.5, Pedestrian 0.25, Cyclist 0.25.
[[nodiscard]] IouThresholds loose_thresholds() noexcept;

// Where a ground-truth object's difficulty comes from.
enum class DifficultySource : std::uint8_t {
  // Object::difficulty as the data set filled it: kitti_difficulty for real KITTI (read_frame),
  // synthetic_difficulty for simulated frames. Difficulty::unknown objects are ignored.
  given,
  // Recomputed from bbox2d, occlusion and truncation with the devkit's table
  // (kitti::kitti_difficulty), whatever Object::difficulty says.
  kitti_2d,
};

// What unmatched detections inside a DontCare region count as.
enum class DontCareRule : std::uint8_t {
  // Ignored (neither TP nor FP) when the part of the detection's 2-D box inside a DontCare
  // box, divided by the detection's 2-D box area, exceeds the class's IoU threshold: the
  // devkit's criterion for its image-plane metric.
  image_box,
  // Counted as false positives. The devkit's BEV and 3D paths behave so in effect: they test
  // the overlap of the 3-D boxes, and DontCare rows carry KITTI's placeholder box far away.
  none,
};

struct EvalConfig {
  IouThresholds iou = strict_thresholds();
  DifficultySource difficulty = DifficultySource::given;
  // The devkit ignores detections whose 2-D box is lower than the level's minimum height
  // (40 px Easy, 25 px Moderate and Hard). Right for real KITTI; wrong where the 2-D box is a
  // projection that is empty for everything behind the camera (synthetic 360-degree data).
  bool detection_min_height = true;
  DontCareRule dont_care = DontCareRule::image_box;

  // Real KITTI: difficulty from the 2-D fields, min-height rule on, DontCare regions.
  [[nodiscard]] static EvalConfig kitti() noexcept;
  // Synthetic frames: the simulator's difficulty, no min-height rule, DontCare regions (which
  // the simulator does not make, so the rule is inert there unless a user adds them).
  [[nodiscard]] static EvalConfig synthetic() noexcept;
};

}  // namespace mixsup::eval
