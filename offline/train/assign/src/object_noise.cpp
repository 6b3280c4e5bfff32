#include "mixsup/train/assign/object_noise.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/footprint.hpp"
#include "mixsup/train/assign/error.hpp"
#include "mixsup/train/assign/gt_database.hpp"

#include "bev_index.hpp"

namespace mixsup::train {

void validate(const ObjectNoiseConfig& c) {
  if (!(c.translation_std >= 0.0) || !std::isfinite(c.translation_std)) {
    throw AssignError("object noise: translation_std must be finite and >= 0, got " +
                      std::to_string(c.translation_std));
  }
  if (!(c.max_rotation >= 0.0) || !std::isfinite(c.max_rotation)) {
    throw AssignError("object noise: max_rotation must be finite and >= 0, got " +
                      std::to_string(c.max_rotation));
  }
  if (c.tries == 0) {
    throw AssignError("object noise: tries must be >= 1");
  }
}

namespace {

struct Move {
  double dx = 0.0;
  double dy = 0.0;
  double dyaw = 0.0;
};

geometry::Box moved(const geometry::Box& b, const Move& m) {
  geometry::Box r = b;
  r.x = static_cast<float>(b.x + m.dx);
  r.y = static_cast<float>(b.y + m.dy);
  r.yaw = geometry::normalize_yaw(static_cast<float>(b.yaw + m.dyaw));
  return r;
}

}  // namespace

ObjectNoiseReport apply_object_noise(const ObjectNoiseConfig& config, labels::Rng& rng,
                                     Sample& sample) {
  validate(config);
  ObjectNoiseReport report;
  const std::size_t nb = sample.boxes.size();
  if (nb == 0) {
    return report;
  }
  // Which box each point belongs to, decided on the original positions.
  constexpr std::uint32_t kNone = 0xFFFFFFFFU;
  const std::size_t n = sample.points.size();
  std::vector<std::uint32_t> owner(n, kNone);
  {
    const detail::BevIndex index(sample.points);
    for (std::size_t k = 0; k < nb; ++k) {
      index.for_each_in_box(sample.boxes[k].box, [&](std::uint32_t i) {
        if (owner[i] == kNone) {
          owner[i] = static_cast<std::uint32_t>(k);
        }
      });
    }
  }
  for (const SampleCluster& c : sample.clusters) {
    for (const std::uint32_t id : c.point_ids) {
      if (id >= n) {
        throw AssignError("object noise: a cluster of frame '" + sample.frame_id +
                          "' names point " + std::to_string(id) + " of " + std::to_string(n));
      }
      owner[id] = kNone;
    }
  }

  std::vector<geometry::BevFootprint> footprints;
  footprints.reserve(nb);
  for (const SampleBox& b : sample.boxes) {
    footprints.push_back(geometry::bev_footprint(b.box));
  }
  std::vector<Move> moves(nb);
  std::vector<geometry::Box> originals(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    originals[k] = sample.boxes[k].box;
    const geometry::Box& original = originals[k];
    for (std::uint32_t t = 0; t < config.tries; ++t) {
      Move m;
      m.dx = config.translation_std * labels::standard_normal(rng);
      m.dy = config.translation_std * labels::standard_normal(rng);
      m.dyaw = labels::uniform(rng, -config.max_rotation, config.max_rotation);
      const geometry::Box candidate = moved(original, m);
      const geometry::BevFootprint fp = geometry::bev_footprint(candidate);
      bool free = true;
      for (std::size_t j = 0; j < nb && free; ++j) {
        free = j == k || geometry::intersection_area(fp, footprints[j]) <= 0.0;
      }
      for (std::size_t c = 0; c < sample.clusters.size() && free; ++c) {
        const SampleCluster& cl = sample.clusters[c];
        free = bev_distance_to_box(candidate, cl.centre.x, cl.centre.y) >
               static_cast<double>(cl.radius);
      }
      if (free) {
        moves[k] = m;
        footprints[k] = fp;
        sample.boxes[k].box = candidate;
        ++report.moved;
        break;
      }
      if (t + 1 == config.tries) {
        ++report.kept;
      }
    }
  }

  // Each point turns about its box's original centre, then shifts with it.
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t k = owner[i];
    if (k == kNone) {
      continue;
    }
    const Move& m = moves[k];
    if (m.dx == 0.0 && m.dy == 0.0 && m.dyaw == 0.0) {
      continue;
    }
    const double cx = originals[k].x;
    const double cy = originals[k].y;
    const double c = std::cos(m.dyaw);
    const double s = std::sin(m.dyaw);
    geometry::Point& p = sample.points[i];
    const double u = p.x - cx;
    const double v = p.y - cy;
    p.x = static_cast<float>(cx + c * u - s * v + m.dx);
    p.y = static_cast<float>(cy + s * u + c * v + m.dy);
    ++report.moved_points;
  }
  return report;
}

}  // namespace mixsup::train
