#include "mixsup/train/assign/gt_database.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "mixsup/geometry/footprint.hpp"
#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/labels/error.hpp"
#include "mixsup/train/assign/error.hpp"

#include "bev_index.hpp"

namespace mixsup::train {

GtDatabase GtDatabase::build(std::span<const io::Frame> frames, const labels::LabelSet& set,
                             const DatabaseConfig& config) {
  try {
    labels::check_fits(frames, set);
  } catch (const labels::LabelError& e) {
    throw AssignError(std::string("gt database: ") + e.what());
  }
  GtDatabase db;
  std::vector<std::uint8_t> inside;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const io::Frame& frame = frames[f];
    inside.resize(frame.points.size());
    // Box labels only: a cluster label has no box to paste, and pasting its points with a box
    // would invent geometry nobody labelled.
    for (const labels::BoxLabel& b : set.frames[f].boxes) {
      if (geometry::check_box(b.box) != geometry::BoxError::none) {
        throw AssignError("gt database: frame '" + frame.id + "', box label of object " +
                          std::to_string(b.object) + ": " +
                          std::string(geometry::describe(geometry::check_box(b.box))));
      }
      std::size_t count = 0;
      (void)geometry::points_in_box(frame.points, b.box, geometry::Region::box3d, 0.0F, inside,
                                    &count);
      if (count < config.min_points[static_cast<std::size_t>(b.cls)]) {
        continue;
      }
      DatabaseEntry e;
      e.cls = b.cls;
      e.box = b.box;
      e.frame_id = frame.id;
      e.frame_index = static_cast<std::uint32_t>(f);
      e.object = b.object;
      e.points.reserve(count);
      for (std::size_t i = 0; i < frame.points.size(); ++i) {
        if (inside[i] != 0) {
          const geometry::Point& p = frame.points[i];
          e.points.push_back({p.x - b.box.x, p.y - b.box.y, p.z - b.box.z, p.intensity});
        }
      }
      db.add(std::move(e));
    }
  }
  return db;
}

std::size_t GtDatabase::size() const noexcept {
  std::size_t n = 0;
  for (const auto& v : by_class_) {
    n += v.size();
  }
  return n;
}

void GtDatabase::add(DatabaseEntry entry) {
  if (geometry::check_box(entry.box) != geometry::BoxError::none) {
    throw AssignError("gt database: entry from frame '" + entry.frame_id + "' has a bad box: " +
                      std::string(geometry::describe(geometry::check_box(entry.box))));
  }
  by_class_[static_cast<std::size_t>(entry.cls)].push_back(std::move(entry));
}

double bev_distance_to_box(const geometry::Box& box, double x, double y) noexcept {
  const double c = std::cos(static_cast<double>(box.yaw));
  const double s = std::sin(static_cast<double>(box.yaw));
  const double dx = x - box.x;
  const double dy = y - box.y;
  const double u = c * dx + s * dy;
  const double v = c * dy - s * dx;
  const double eu = std::max(std::fabs(u) - 0.5 * box.l, 0.0);
  const double ev = std::max(std::fabs(v) - 0.5 * box.w, 0.0);
  return std::hypot(eu, ev);
}

PasteReport copy_paste(const GtDatabase& database, const PasteConfig& config, labels::Rng& rng,
                       Sample& sample) {
  PasteReport report;
  std::vector<geometry::BevFootprint> taken;
  taken.reserve(sample.boxes.size() + 32);
  for (const SampleBox& b : sample.boxes) {
    taken.push_back(geometry::bev_footprint(b.box));
  }
  std::vector<const DatabaseEntry*> pasted;
  for (std::size_t k = 0; k < io::kNumObjectClasses; ++k) {
    const auto entries = database.entries(static_cast<io::ObjectClass>(k));
    const std::size_t m = std::min<std::size_t>(config.attempts[k], entries.size());
    // Partial Fisher-Yates: m distinct entries in random order (the order decides which of two
    // colliding candidates wins).
    std::vector<std::size_t> order(entries.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    for (std::size_t i = 0; i < m; ++i) {
      const auto j = i + static_cast<std::size_t>(labels::uniform_index(rng, order.size() - i));
      std::swap(order[i], order[j]);
      const DatabaseEntry& e = entries[order[i]];
      ++report.attempted[k];
      const geometry::BevFootprint fp = geometry::bev_footprint(e.box);
      const bool hits_box = std::any_of(taken.begin(), taken.end(), [&](const auto& t) {
        return geometry::intersection_area(fp, t) > 0.0;
      });
      if (hits_box) {
        ++report.rejected_box[k];
        continue;
      }
      const bool hits_cluster =
          std::any_of(sample.clusters.begin(), sample.clusters.end(), [&](const SampleCluster& c) {
            return bev_distance_to_box(e.box, c.centre.x, c.centre.y) <=
                   static_cast<double>(c.radius);
          });
      if (hits_cluster) {
        ++report.rejected_cluster[k];
        continue;
      }
      taken.push_back(fp);
      pasted.push_back(&e);
      ++report.pasted[k];
    }
  }
  if (pasted.empty()) {
    return report;
  }

  // Remove the points a pasted object would hide; keep every cluster point (the circle rule
  // keeps them out of pasted boxes, this keeps the ids valid even on a boundary tie).
  const std::size_t n = sample.points.size();
  std::vector<std::uint8_t> keep(n, 1);
  const detail::BevIndex index(sample.points);
  for (const DatabaseEntry* e : pasted) {
    index.for_each_in_box(e->box, [&](std::uint32_t i) { keep[i] = 0; });
  }
  bool remap = false;
  for (const SampleCluster& c : sample.clusters) {
    for (const std::uint32_t id : c.point_ids) {
      if (id >= n) {
        throw AssignError("copy_paste: a cluster of frame '" + sample.frame_id + "' names point " +
                          std::to_string(id) + " of " + std::to_string(n));
      }
      keep[id] = 1;
      remap = true;
    }
  }
  // Compacted in place (the order of the kept points is unchanged): a frame's points are
  // megabytes, and a fresh copy per sample costs more in page faults than the work itself.
  std::vector<std::uint32_t> new_index(remap ? n : 0);
  std::size_t w = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i] != 0) {
      if (remap) {
        new_index[i] = static_cast<std::uint32_t>(w);
      }
      sample.points[w++] = sample.points[i];
    }
  }
  report.removed_points = n - w;
  sample.points.resize(w);
  for (SampleCluster& c : sample.clusters) {
    for (std::uint32_t& id : c.point_ids) {
      id = new_index[id];
    }
  }
  std::size_t added = 0;
  for (const DatabaseEntry* e : pasted) {
    added += e->points.size();
  }
  sample.points.reserve(w + added);
  for (const DatabaseEntry* e : pasted) {
    for (const geometry::Point& p : e->points) {
      sample.points.push_back({p.x + e->box.x, p.y + e->box.y, p.z + e->box.z, p.intensity});
    }
    sample.boxes.push_back({e->cls, e->box});
  }
  report.added_points = added;
  return report;
}

}  // namespace mixsup::train
