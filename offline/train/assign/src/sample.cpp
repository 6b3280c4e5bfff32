#include "mixsup/train/assign/sample.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mixsup/labels/cluster.hpp"
#include "mixsup/train/assign/error.hpp"

#include "bev_index.hpp"

namespace mixsup::train {
namespace {

struct Extent {
  float lo[3];
  float hi[3];
  bool empty = true;

  Extent() {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a) {
      lo[a] = kInf;
      hi[a] = -kInf;
    }
  }
  void add(const geometry::Point& p) {
    const float v[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], v[a]);
      hi[a] = std::max(hi[a], v[a]);
    }
    empty = false;
  }
  // In double, as labels::make_cluster does, so both definitions give the same float.
  [[nodiscard]] geometry::Vec3 mid() const {
    const auto m = [&](int a) {
      return static_cast<float>(0.5 * (static_cast<double>(lo[a]) + static_cast<double>(hi[a])));
    };
    return {m(0), m(1), m(2)};
  }
};

}  // namespace

Sample make_sample(const io::Frame& frame, const labels::FrameLabels& fl) {
  if (frame.id != fl.frame_id) {
    throw AssignError("labels of frame '" + fl.frame_id + "' given with frame '" + frame.id + "'");
  }
  Sample s;
  s.frame_id = frame.id;
  s.points = frame.points;
  s.boxes.reserve(fl.boxes.size());
  for (const labels::BoxLabel& b : fl.boxes) {
    if (const geometry::BoxError e = geometry::check_box(b.box); e != geometry::BoxError::none) {
      throw AssignError("frame '" + frame.id + "': box label of object " +
                        std::to_string(b.object) + ": " + std::string(geometry::describe(e)));
    }
    s.boxes.push_back({b.cls, b.box});
  }
  s.clusters.reserve(fl.clusters.size());
  for (const labels::ClusterLabel& c : fl.clusters) {
    for (const std::uint32_t id : c.point_ids) {
      if (id >= frame.points.size()) {
        throw AssignError("frame '" + frame.id + "': cluster of object " +
                          std::to_string(c.object) + " names point " + std::to_string(id) + " of " +
                          std::to_string(frame.points.size()));
      }
    }
    if (!std::isfinite(c.centre.x) || !std::isfinite(c.centre.y) || !std::isfinite(c.centre.z) ||
        !std::isfinite(c.radius)) {
      throw AssignError("frame '" + frame.id + "': cluster of object " + std::to_string(c.object) +
                        " has a non-finite centre or radius");
    }
    s.clusters.push_back({c.cls, c.centre, c.radius, c.point_ids});
  }
  return s;
}

void refresh_cluster_centres(Sample& sample) {
  for (SampleCluster& c : sample.clusters) {
    if (c.point_ids.empty()) {
      continue;
    }
    Extent e;
    for (const std::uint32_t id : c.point_ids) {
      e.add(sample.points.at(id));
    }
    c.centre = e.mid();
    double r2 = 0.0;
    for (const std::uint32_t id : c.point_ids) {
      const double dx = static_cast<double>(sample.points[id].x) - c.centre.x;
      const double dy = static_cast<double>(sample.points[id].y) - c.centre.y;
      r2 = std::max(r2, dx * dx + dy * dy);
    }
    c.radius =
        static_cast<float>(std::sqrt(r2) + static_cast<double>(labels::kClusterRadiusMargin));
  }
}

geometry::Vec3 detail::box_cluster_centre(const BevIndex& index,
                                          std::span<const geometry::Point> points,
                                          const geometry::Box& box) {
  Extent e;
  index.for_each_in_box(box, [&](std::uint32_t i) { e.add(points[i]); });
  if (e.empty) {
    return {box.x, box.y, box.z};
  }
  return e.mid();
}

geometry::Vec3 box_cluster_centre(std::span<const geometry::Point> points,
                                  const geometry::Box& box) {
  return detail::box_cluster_centre(detail::BevIndex(points), points, box);
}

}  // namespace mixsup::train
