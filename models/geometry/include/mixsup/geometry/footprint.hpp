#pragma once
// A box's BEV outline prepared for repeated overlap tests (NMS, IoU matrices): computed once
// per box so pairwise tests do no trigonometry.

#include <array>

#include "mixsup/geometry/box.hpp"

namespace mixsup::geometry {

struct BevFootprint {
  double cx;
  double cy;
  // Corners relative to (cx, cy), counter-clockwise, as x0, y0, x1, y1, ...: relative
  // coordinates keep the clipping accurate far from the origin.
  std::array<double, 8> corners;
  double radius;  // circumradius, for a cheap rejection of distant pairs
  double area;
};

[[nodiscard]] BevFootprint bev_footprint(const Box& box) noexcept;
[[nodiscard]] double intersection_area(const BevFootprint& a, const BevFootprint& b) noexcept;
[[nodiscard]] float iou(const BevFootprint& a, const BevFootprint& b) noexcept;

}  // namespace mixsup::geometry
