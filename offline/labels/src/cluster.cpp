#include "mixsup/labels/cluster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/labels/error.hpp"

namespace mixsup::labels {

ClusterLabel make_cluster(std::span<const geometry::Point> points,
                          std::vector<std::uint32_t> point_ids, io::ObjectClass cls,
                          std::uint32_t object) {
  if (point_ids.empty()) {
    throw LabelError("cluster of object " + std::to_string(object) +
                     " has no point, so it has no centre");
  }
  std::sort(point_ids.begin(), point_ids.end());
  point_ids.erase(std::unique(point_ids.begin(), point_ids.end()), point_ids.end());
  if (point_ids.back() >= points.size()) {
    throw LabelError("cluster of object " + std::to_string(object) + " names point " +
                     std::to_string(point_ids.back()) + " of a frame with " +
                     std::to_string(points.size()) + " points");
  }
  constexpr float kInf = std::numeric_limits<float>::infinity();
  float lo[3] = {kInf, kInf, kInf};
  float hi[3] = {-kInf, -kInf, -kInf};
  for (const std::uint32_t id : point_ids) {
    const geometry::Point& p = points[id];
    const float v[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], v[a]);
      hi[a] = std::max(hi[a], v[a]);
    }
  }
  ClusterLabel c;
  c.object = object;
  c.cls = cls;
  // Midpoints in double: (lo + hi) in float could round differently from the true midpoint.
  const auto mid = [&](int a) {
    return static_cast<float>(0.5 * (static_cast<double>(lo[a]) + static_cast<double>(hi[a])));
  };
  c.centre = {mid(0), mid(1), mid(2)};
  double r2 = 0.0;
  for (const std::uint32_t id : point_ids) {
    const double dx = static_cast<double>(points[id].x) - c.centre.x;
    const double dy = static_cast<double>(points[id].y) - c.centre.y;
    r2 = std::max(r2, dx * dx + dy * dy);
  }
  c.radius = static_cast<float>(std::sqrt(r2) + static_cast<double>(kClusterRadiusMargin));
  c.point_ids = std::move(point_ids);
  return c;
}

std::vector<std::uint32_t> point_ids_in_box(std::span<const geometry::Point> points,
                                            const geometry::Box& box, geometry::Region region) {
  std::vector<std::uint8_t> mask(points.size());
  std::size_t count = 0;
  // The mask is sized to the points, so the only failure (output_too_small) cannot happen.
  (void)geometry::points_in_box(points, box, region, 0.0F, mask, &count);
  std::vector<std::uint32_t> ids;
  ids.reserve(count);
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (mask[i] != 0) {
      ids.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return ids;
}

}  // namespace mixsup::labels
