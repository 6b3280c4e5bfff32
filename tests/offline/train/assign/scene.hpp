#pragma once
// Hand-made samples for the assignment and augmentation tests: objects whose points fill
// (part of) their boxes on a grid.

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train::testing {

// n x n x n points inside box (u, v, w from lo to hi of the box's half extents, in fractions
// of l, w, h: the default fills the box with the outermost points a quarter step from the
// faces). Returns the ids of the appended points.
inline std::vector<std::uint32_t> fill_box(std::vector<geometry::Point>& points,
                                           const geometry::Box& box, int n, float u_lo = -0.5F,
                                           float u_hi = 0.5F) {
  std::vector<std::uint32_t> ids;
  const float c = std::cos(box.yaw);
  const float s = std::sin(box.yaw);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const auto at = [n](int q) {
          return (static_cast<float>(q) + 0.5F) / static_cast<float>(n);
        };
        const float u = box.l * (u_lo + (u_hi - u_lo) * at(i));
        const float v = box.w * (at(j) - 0.5F);
        const float w = box.h * (at(k) - 0.5F);
        ids.push_back(static_cast<std::uint32_t>(points.size()));
        points.push_back({box.x + c * u - s * v, box.y + s * u + c * v, box.z + w, 0.5F});
      }
    }
  }
  return ids;
}

// Appends a cluster label over the given points of the sample, centre and radius as labels
// define them, and returns it.
inline const SampleCluster& add_cluster(Sample& s, io::ObjectClass cls,
                                        std::vector<std::uint32_t> ids) {
  SampleCluster c;
  c.cls = cls;
  c.point_ids = std::move(ids);
  s.clusters.push_back(std::move(c));
  refresh_cluster_centres(s);
  return s.clusters.back();
}

}  // namespace mixsup::train::testing
