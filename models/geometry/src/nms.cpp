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

// The greedy loop shared by both NMS kinds. A candidate survives when no box kept so far
// overlaps it, which is the classic "each kept box suppresses the rest" in another order: this
// one touches only the compact list of kept boxes and stops as soon as post_max are kept, so
// it costs at most k * post_max overlap tests.
template <typename Prepare, typename Overlaps, typename Store>
NmsResult greedy(std::span<const std::int32_t> order, std::size_t k, std::size_t post_max,
                 std::span<std::int32_t> keep, Prepare prepare, Overlaps overlaps,
                 Store store) noexcept {
  NmsResult result;
  for (std::size_t p = 0; p < k && result.kept < post_max; ++p) {
    const std::int32_t i = order[p];
    const auto candidate = prepare(i);
    bool suppressed = false;
    for (std::size_t m = 0; m < result.kept && !suppressed; ++m) {
      suppressed = overlaps(m, candidate);
    }
    if (!suppressed) {
      store(result.kept, candidate);
      keep[result.kept++] = i;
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
  if (scratch.footprints.size() < std::min({boxes.size(), limits.pre_max, limits.post_max})) {
    return {Status::scratch_too_small, 0};
  }
  const std::size_t k = rank(scores, limits.pre_max, scratch.order);
  const std::span<BevFootprint> kept = scratch.footprints;
  return greedy(
      scratch.order, k, limits.post_max, keep,
      [&](std::int32_t i) { return bev_footprint(boxes[static_cast<std::size_t>(i)]); },
      [&](std::size_t m, const BevFootprint& c) {
        // Inline rejection of distant pairs: most kept boxes are far from a candidate.
        const double dx = c.cx - kept[m].cx;
        const double dy = c.cy - kept[m].cy;
        const double reach = c.radius + kept[m].radius;
        return dx * dx + dy * dy < reach * reach && iou(kept[m], c) > iou_threshold;
      },
      [&](std::size_t m, const BevFootprint& c) { kept[m] = c; });
}

NmsResult nms_circle(std::span<const Box> boxes, std::span<const float> scores, float radius,
                     NmsLimits limits, NmsScratch scratch, std::span<std::int32_t> keep) noexcept {
  if (const Status s = check_sizes(boxes, scores, limits, scratch.order, keep); s != Status::ok) {
    return {s, 0};
  }
  const std::size_t k = rank(scores, limits.pre_max, scratch.order);
  const double r2 = static_cast<double>(radius) * radius;
  // keep[0, m) doubles as the list of kept boxes; at most post_max of them, so it stays hot.
  return greedy(
      scratch.order, k, limits.post_max, keep,
      [&](std::int32_t i) -> const Box& { return boxes[static_cast<std::size_t>(i)]; },
      [&](std::size_t m, const Box& c) {
        const Box& a = boxes[static_cast<std::size_t>(keep[m])];
        const double dx = static_cast<double>(a.x) - c.x;
        const double dy = static_cast<double>(a.y) - c.y;
        return dx * dx + dy * dy <= r2;
      },
      [](std::size_t, const Box&) {});
}

}  // namespace mixsup::geometry
