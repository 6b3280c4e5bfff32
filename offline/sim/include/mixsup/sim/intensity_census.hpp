#pragma once
// What the intensity of a data set looks like, measured the same way on real KITTI frames and on
// simulated ones, so that the simulator's appearance can be fitted to the real sensor and the
// fit checked (offline/sim/README.md, "Appearance").
//
// Only what both kinds of data carry is used: points and labelled boxes, no point classes. The
// census looks inside the front camera's field of view (x > 0, |y| < 0.8 x, where KITTI labels
// every object) and splits the points into groups:
//   road_near / road_far: ground returns (within 0.15 m of the lowest point of their 2 m cell,
//     where that cell reaches the ground) 3-20 m and 20-40 m away;
//   car, pedestrian, cyclist: points inside a labelled box of that type;
//   other: everything else above the ground (walls, vegetation, poles, clutter, unlabelled).
// Points inside boxes of other labelled types (Van, Truck, ...) are left out.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "mixsup/io/frame.hpp"

namespace mixsup::sim {

enum class IntensityGroup : std::uint8_t { road_near, road_far, car, pedestrian, cyclist, other };
inline constexpr std::size_t kIntensityGroups = 6;
[[nodiscard]] std::string_view intensity_group_name(IntensityGroup g) noexcept;

struct IntensitySummary {
  std::size_t count = 0;
  double zero_share = 0.0;           // exact zeros
  std::array<double, 5> quantile{};  // 10, 25, 50, 75, 90 %
  double mean = 0.0;
  // True when every value is a multiple of 0.01 (KITTI's files are): the driver's quantisation.
  bool hundredths = false;
};

class IntensityCensus {
 public:
  void add(const io::Frame& frame);
  [[nodiscard]] IntensitySummary summary(IntensityGroup g) const;
  [[nodiscard]] std::size_t frames() const noexcept { return frames_; }

 private:
  std::array<std::vector<float>, kIntensityGroups> values_;
  std::size_t frames_ = 0;
};

}  // namespace mixsup::sim
