#pragma once
// Which points lie inside rotated boxes. "Inside" is closed: |u| <= l/2 + margin along the
// heading, |v| <= w/2 + margin across it, and for Region::box3d also |dz| <= h/2 + margin.
// A negative margin shrinks the box.

#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/geometry/status.hpp"

namespace mixsup::geometry {

enum class Region : std::uint8_t { bev, box3d };

[[nodiscard]] bool point_in_box(const Point& p, const Box& box, Region region,
                                float margin = 0.0F) noexcept;

// mask[i] = 1 if points[i] is inside, else 0; *count receives the number inside.
[[nodiscard]] Status points_in_box(std::span<const Point> points, const Box& box, Region region,
                                   float margin, std::span<std::uint8_t> mask,
                                   std::size_t* count = nullptr) noexcept;

// box_of_point[i] = index of the first box (in span order) holding points[i], or -1.
[[nodiscard]] Status assign_points_to_boxes(std::span<const Point> points,
                                            std::span<const Box> boxes, Region region, float margin,
                                            std::span<std::int32_t> box_of_point) noexcept;

// counts[j] = number of points inside boxes[j] (a point inside two boxes counts for both).
[[nodiscard]] Status count_points_in_boxes(std::span<const Point> points,
                                           std::span<const Box> boxes, Region region, float margin,
                                           std::span<std::int32_t> counts) noexcept;

}  // namespace mixsup::geometry
