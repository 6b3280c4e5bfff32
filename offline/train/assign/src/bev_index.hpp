#pragma once
// Points binned on a BEV grid, so "which points are inside this box" visits only the cells
// under the box instead of every point of the frame (a frame has ~1e5 points and a sample tens
// of boxes and pastes). Private to the library.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"

namespace mixsup::train::detail {

class BevIndex {
 public:
  explicit BevIndex(std::span<const geometry::Point> points);

  // Calls f(i) for every point i inside box (3D, closed: geometry::points_in_box's test), in
  // no particular order.
  template <class F>
  void for_each_in_box(const geometry::Box& box, F&& f) const {
    if (order_.empty()) {
      return;
    }
    const float c = std::cos(box.yaw);
    const float s = std::sin(box.yaw);
    const float hl = 0.5F * box.l;
    const float hw = 0.5F * box.w;
    const float hh = 0.5F * box.h;
    // The footprint's axis-aligned bounds, widened a little so rounding never drops a cell.
    const double ex = std::fabs(c) * hl + std::fabs(s) * hw + 1e-3;
    const double ey = std::fabs(s) * hl + std::fabs(c) * hw + 1e-3;
    const auto cell_of = [&](double v, double v0, std::int32_t n) {
      const double q = std::floor((v - v0) / cell_);
      return static_cast<std::int32_t>(std::clamp(q, -1.0, static_cast<double>(n)));
    };
    const std::int32_t cx0 = std::max(cell_of(box.x - ex, x0_, nx_), 0);
    const std::int32_t cx1 = std::min(cell_of(box.x + ex, x0_, nx_), nx_ - 1);
    const std::int32_t cy0 = std::max(cell_of(box.y - ey, y0_, ny_), 0);
    const std::int32_t cy1 = std::min(cell_of(box.y + ey, y0_, ny_), ny_ - 1);
    for (std::int32_t cy = cy0; cy <= cy1; ++cy) {
      for (std::int32_t cx = cx0; cx <= cx1; ++cx) {
        const auto cell = static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_) +
                          static_cast<std::size_t>(cx);
        for (std::uint32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
          const std::uint32_t i = order_[k];
          const geometry::Point& p = points_[i];
          const float dx = p.x - box.x;
          const float dy = p.y - box.y;
          const float u = c * dx + s * dy;
          const float v = c * dy - s * dx;
          if (std::fabs(u) <= hl && std::fabs(v) <= hw && std::fabs(p.z - box.z) <= hh) {
            f(i);
          }
        }
      }
    }
  }

 private:
  std::span<const geometry::Point> points_;
  double x0_ = 0.0;
  double y0_ = 0.0;
  double cell_ = 1.0;
  std::int32_t nx_ = 0;
  std::int32_t ny_ = 0;
  std::vector<std::uint32_t> start_;  // per cell, its first entry in order_ (CSR)
  std::vector<std::uint32_t> order_;  // point ids grouped by cell; non-finite points left out
};

// sample.hpp's box_cluster_centre over an index of points.
[[nodiscard]] geometry::Vec3 box_cluster_centre(const BevIndex& index,
                                                std::span<const geometry::Point> points,
                                                const geometry::Box& box);

}  // namespace mixsup::train::detail
