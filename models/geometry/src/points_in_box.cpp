#include "mixsup/geometry/points_in_box.hpp"

#include <cmath>

namespace mixsup::geometry {
namespace {

// A box in the form the per-point test wants: its rotation and half extents with the margin.
struct Probe {
  float x;
  float y;
  float z;
  float c;
  float s;
  float hl;
  float hw;
  float hh;
  bool bev_only;

  Probe(const Box& b, Region region, float margin) noexcept
      : x(b.x),
        y(b.y),
        z(b.z),
        c(std::cos(b.yaw)),
        s(std::sin(b.yaw)),
        hl(0.5F * b.l + margin),
        hw(0.5F * b.w + margin),
        hh(0.5F * b.h + margin),
        bev_only(region == Region::bev) {}

  // Written without short-circuits so the compiler can vectorise loops over points.
  [[nodiscard]] bool contains(const Point& p) const noexcept {
    const float dx = p.x - x;
    const float dy = p.y - y;
    const float u = c * dx + s * dy;
    const float v = c * dy - s * dx;
    const bool in_bev = (std::fabs(u) <= hl) & (std::fabs(v) <= hw);
    const bool in_z = bev_only | (std::fabs(p.z - z) <= hh);
    return in_bev & in_z;
  }
};

}  // namespace

bool point_in_box(const Point& p, const Box& box, Region region, float margin) noexcept {
  return Probe(box, region, margin).contains(p);
}

Status points_in_box(std::span<const Point> points, const Box& box, Region region, float margin,
                     std::span<std::uint8_t> mask, std::size_t* count) noexcept {
  if (mask.size() < points.size()) {
    return Status::output_too_small;
  }
  const Probe probe(box, region, margin);
  std::size_t n = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const bool in = probe.contains(points[i]);
    mask[i] = static_cast<std::uint8_t>(in);
    n += static_cast<std::size_t>(in);
  }
  if (count != nullptr) {
    *count = n;
  }
  return Status::ok;
}

Status assign_points_to_boxes(std::span<const Point> points, std::span<const Box> boxes,
                              Region region, float margin,
                              std::span<std::int32_t> box_of_point) noexcept {
  if (box_of_point.size() < points.size()) {
    return Status::output_too_small;
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    box_of_point[i] = -1;
  }
  // Box-major: each pass streams the points once and stays vectorisable; visiting boxes in
  // order and writing only unassigned points gives "first box wins".
  for (std::size_t j = 0; j < boxes.size(); ++j) {
    const Probe probe(boxes[j], region, margin);
    const auto id = static_cast<std::int32_t>(j);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const bool take = probe.contains(points[i]) & (box_of_point[i] < 0);
      box_of_point[i] = take ? id : box_of_point[i];
    }
  }
  return Status::ok;
}

Status count_points_in_boxes(std::span<const Point> points, std::span<const Box> boxes,
                             Region region, float margin, std::span<std::int32_t> counts) noexcept {
  if (counts.size() < boxes.size()) {
    return Status::output_too_small;
  }
  for (std::size_t j = 0; j < boxes.size(); ++j) {
    const Probe probe(boxes[j], region, margin);
    std::int32_t n = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      n += static_cast<std::int32_t>(probe.contains(points[i]));
    }
    counts[j] = n;
  }
  return Status::ok;
}

}  // namespace mixsup::geometry
