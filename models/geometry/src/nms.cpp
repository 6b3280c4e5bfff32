#include "mixsup/geometry/nms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mixsup::geometry {
namespace {

// Puts the best min(n, pre_max) indices, best first, in order[0, k) and returns k. std::sort
// and std::partial_sort work in place; the index tie-break makes the order total, so the
// result does not depend on the sort algorithm.
std::size_t rank(std::span<const float> scores, std::size_t pre_max,
                 std::span<std::int32_t> order) noexcept {
  const std::size_t n = scores.size();
  for (std::size_t i = 0; i < n; ++i) {
    order[i] = static_cast<std::int32_t>(i);
  }
  const auto key = [&](std::int32_t i) {
    const float s = scores[static_cast<std::size_t>(i)];
    return std::isnan(s) ? -std::numeric_limits<float>::infinity() : s;
  };
  const auto better = [&](std::int32_t a, std::int32_t b) {
    const float ka = key(a);
    const float kb = key(b);
    return ka > kb || (ka == kb && a < b);
  };
  const std::size_t k = std::min(n, pre_max);
  const auto first = order.begin();
  const auto last = first + static_cast<std::ptrdiff_t>(n);
  const auto middle = first + static_cast<std::ptrdiff_t>(k);
  if (k == n) {
    std::sort(first, last, better);
  } else {
    std::partial_sort(first, middle, last, better);
  }
  return k;
}

// The greedy loop shared by both NMS kinds. order[0, k) is ranked; a suppressed candidate's
// slot is set to -1. overlaps(p, q) answers for ranks p < q.
template <typename Overlaps>
NmsResult greedy(std::span<std::int32_t> order, std::size_t k, std::size_t post_max,
                 std::span<std::int32_t> keep, Overlaps overlaps) noexcept {
  NmsResult result;
  for (std::size_t p = 0; p < k && result.kept < post_max; ++p) {
    if (order[p] < 0) {
      continue;
    }
    keep[result.kept++] = order[p];
    for (std::size_t q = p + 1; q < k; ++q) {
      if (order[q] >= 0 && overlaps(p, q)) {
        order[q] = -1;
      }
    }
  }
  return result;
}

Status check_sizes(std::span<const Box> boxes, std::span<const float> scores, NmsLimits limits,
                   std::span<const std::int32_t> order, std::span<const std::int32_t> keep) {
  if (boxes.size() != scores.size()) {
    return Status::size_mismatch;
  }
  if (order.size() < boxes.size()) {
    return Status::scratch_too_small;
  }
  const std::size_t most = std::min({boxes.size(), limits.pre_max, limits.post_max});
  if (keep.size() < most) {
    return Status::output_too_small;
  }
  return Status::ok;
}

}  // namespace

NmsResult nms_bev(std::span<const Box> boxes, std::span<const float> scores, float iou_threshold,
                  NmsLimits limits, NmsScratch scratch, std::span<std::int32_t> keep) noexcept {
  if (const Status s = check_sizes(boxes, scores, limits, scratch.order, keep); s != Status::ok) {
    return {s, 0};
  }
  const std::size_t k = std::min(boxes.size(), limits.pre_max);
  if (scratch.footprints.size() < k) {
    return {Status::scratch_too_small, 0};
  }
  rank(scores, limits.pre_max, scratch.order);
  for (std::size_t p = 0; p < k; ++p) {
    scratch.footprints[p] = bev_footprint(boxes[static_cast<std::size_t>(scratch.order[p])]);
  }
  const std::span<const BevFootprint> fp = scratch.footprints;
  return greedy(scratch.order, k, limits.post_max, keep,
                [&](std::size_t p, std::size_t q) { return iou(fp[p], fp[q]) > iou_threshold; });
}

NmsResult nms_circle(std::span<const Box> boxes, std::span<const float> scores, float radius,
                     NmsLimits limits, NmsScratch scratch, std::span<std::int32_t> keep) noexcept {
  if (const Status s = check_sizes(boxes, scores, limits, scratch.order, keep); s != Status::ok) {
    return {s, 0};
  }
  const std::size_t k = rank(scores, limits.pre_max, scratch.order);
  const std::span<const std::int32_t> order = scratch.order;
  // The slots of suppressed candidates turn -1, but greedy never asks about those, so rank p
  // still names the same box when it asks.
  const double r2 = static_cast<double>(radius) * radius;
  return greedy(scratch.order, k, limits.post_max, keep, [&](std::size_t p, std::size_t q) {
    const Box& a = boxes[static_cast<std::size_t>(order[p])];
    const Box& b = boxes[static_cast<std::size_t>(order[q])];
    const double dx = static_cast<double>(a.x) - b.x;
    const double dy = static_cast<double>(a.y) - b.y;
    return dx * dx + dy * dy <= r2;
  });
}

}  // namespace mixsup::geometry
