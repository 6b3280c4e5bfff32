#pragma once
// Where the CenterPoint head's output map lies in the LiDAR frame. Pixel (row r, col c) covers
// x in [x_min + c cell, x_min + (c + 1) cell), y in [y_min + r cell, y_min + (r + 1) cell):
// rows index y, columns index x. Maps are NHWC, pixel index r * cols + c. The defaults mirror
// the centerpoint-pillar defaults (models/detectors config.hpp: 0.32 m pillars at stride 2).

#include <cstddef>
#include <cstdint>
#include <optional>

namespace mixsup::train {

inline constexpr int kNumHeatmapChannels = 3;     // io::ObjectClass order
inline constexpr int kNumRegressionChannels = 8;  // dx dy z log l, log w, log h, sin, cos

// Index of each regression channel.
enum RegressionChannel : int {
  kDx = 0,
  kDy = 1,
  kZ = 2,
  kLogL = 3,
  kLogW = 4,
  kLogH = 5,
  kSinYaw = 6,
  kCosYaw = 7,
};

struct HeadGeometry {
  float x_min = 0.0F;
  float y_min = -25.6F;
  float cell = 0.64F;  // metres per head pixel (pillar size times the head stride)
  std::int32_t rows = 80;
  std::int32_t cols = 80;

  [[nodiscard]] std::size_t pixels() const noexcept {
    return static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols);
  }
  // Continuous map coordinates (in cells from the map's lower corner), double so a pixel
  // boundary does not move with float rounding far from the origin.
  [[nodiscard]] double col_coord(double x) const noexcept { return (x - x_min) / cell; }
  [[nodiscard]] double row_coord(double y) const noexcept { return (y - y_min) / cell; }
};

struct Pixel {
  std::int32_t row;
  std::int32_t col;
};

// Throws AssignError unless cell > 0, rows > 0, cols > 0 and everything finite.
void validate(const HeadGeometry& geometry);

// The pixel holding BEV position (x, y) (floor of the map coordinates), or nothing when it lies
// outside the map. CenterPoint truncates toward zero (astype(int32)), which would put positions
// just below the map's lower edge on row or column 0; floor keeps them out.
[[nodiscard]] std::optional<Pixel> pixel_of(const HeadGeometry& geometry, double x,
                                            double y) noexcept;

}  // namespace mixsup::train
