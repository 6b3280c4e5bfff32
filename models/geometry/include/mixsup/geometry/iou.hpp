#pragma once
// Overlap of boxes: rotated BEV IoU by exact convex-polygon intersection (double precision
// inside), 3D IoU as BEV intersection area times height overlap, and the axis-aligned
// "nearest" BEV IoU that anchor matching uses. Degenerate boxes give 0, never NaN.

#include <span>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/status.hpp"

namespace mixsup::geometry {

[[nodiscard]] double bev_intersection_area(const Box& a, const Box& b) noexcept;
[[nodiscard]] float iou_bev(const Box& a, const Box& b) noexcept;
[[nodiscard]] float iou_3d(const Box& a, const Box& b) noexcept;

// The box with yaw snapped to the nearer of 0 and 90 degrees (l and w swap for 90), as an
// axis-aligned rectangle; the IoU of two such rectangles.
[[nodiscard]] float iou_bev_nearest(const Box& a, const Box& b) noexcept;

// Row-major |a| x |b| matrices: out[i * b.size() + j] = iou(a[i], b[j]).
[[nodiscard]] Status iou_bev_matrix(std::span<const Box> a, std::span<const Box> b,
                                    std::span<float> out) noexcept;
[[nodiscard]] Status iou_3d_matrix(std::span<const Box> a, std::span<const Box> b,
                                   std::span<float> out) noexcept;
[[nodiscard]] Status iou_bev_nearest_matrix(std::span<const Box> a, std::span<const Box> b,
                                            std::span<float> out) noexcept;

}  // namespace mixsup::geometry
