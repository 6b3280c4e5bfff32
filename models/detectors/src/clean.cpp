#include "mixsup/detectors/clean.hpp"

#include <cmath>

#include "mixsup/geometry/iou.hpp"

namespace mixsup::detectors {
namespace {

bool finite(const Detection& d) noexcept {
  const geometry::Box& b = d.box;
  return std::isfinite(d.score) && std::isfinite(b.x) && std::isfinite(b.y) && std::isfinite(b.z) &&
         std::isfinite(b.l) && std::isfinite(b.w) && std::isfinite(b.h) && std::isfinite(b.yaw);
}

// Same place, by centre distance or rotated BEV IoU. The IoU is computed only where the two
// footprints' circumcircles meet (it is 0 otherwise).
bool same_place(const geometry::Box& a, const geometry::Box& b, const CleanOptions& o) noexcept {
  const float dx = a.x - b.x;
  const float dy = a.y - b.y;
  const float d2 = dx * dx + dy * dy;
  if (o.duplicate_distance > 0.0F && d2 < o.duplicate_distance * o.duplicate_distance) {
    return true;
  }
  if (o.duplicate_iou >= 1.0F) {
    return false;
  }
  const float reach = 0.5F * (std::hypot(a.l, a.w) + std::hypot(b.l, b.w));
  if (d2 >= reach * reach) {
    return false;
  }
  return geometry::iou_bev(a, b) > o.duplicate_iou;
}

}  // namespace

const char* check(const CleanOptions& o) noexcept {
  if (!std::isfinite(o.min_score) || o.min_score < 0.0F) {
    return "min score must be a finite number >= 0";
  }
  if (!std::isfinite(o.duplicate_distance) || o.duplicate_distance < 0.0F) {
    return "duplicate distance must be a finite number >= 0";
  }
  if (!(o.duplicate_iou >= 0.0F)) {
    return "duplicate IoU must be a number >= 0 (>= 1: off)";
  }
  return nullptr;
}

std::size_t clean_detections(std::span<Detection> dets, const CleanOptions& o,
                             CleanStats& stats) noexcept {
  stats = CleanStats{};
  // 1 + 2: compact what is finite and scores enough.
  std::size_t n = 0;
  for (const Detection& d : dets) {
    if (!finite(d)) {
      ++stats.non_finite;
    } else if (d.score < o.min_score) {
      ++stats.below_score;
    } else {
      dets[n++] = d;
    }
  }
  // 3: best first; stable insertion sort (the decoder's output is already nearly in order).
  for (std::size_t i = 1; i < n; ++i) {
    const Detection d = dets[i];
    std::size_t j = i;
    while (j > 0 && dets[j - 1].score < d.score) {
      dets[j] = dets[j - 1];
      --j;
    }
    dets[j] = d;
  }
  // 4: greedy class-agnostic suppression against the kept ones.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bool duplicate = false;
    for (std::size_t k = 0; k < kept && !duplicate; ++k) {
      duplicate = dets[k].cls != dets[i].cls && same_place(dets[k].box, dets[i].box, o);
    }
    if (duplicate) {
      ++stats.duplicates;
    } else {
      dets[kept++] = dets[i];
    }
  }
  // 5: the cap.
  if (o.max_objects > 0 && kept > o.max_objects) {
    stats.capped = kept - o.max_objects;
    kept = o.max_objects;
  }
  return kept;
}

}  // namespace mixsup::detectors
