#include "suppress.hpp"

#include <algorithm>

namespace mixsup::detectors::detail {

DecodeResult suppress_per_class(const Decode& d, const DecodeScratch& scratch,
                                std::span<const std::int32_t> order, DecodeResult result,
                                std::span<Detection> out) noexcept {
  const std::size_t used = order.size();
  // Suppress within each class's run; `keep` collects indices into the ordered arrays.
  const auto post = static_cast<std::size_t>(d.post_max);
  std::size_t kept = 0;
  for (std::size_t begin = 0; begin < used;) {
    const std::int32_t cls = scratch.classes[static_cast<std::size_t>(order[begin])];
    std::size_t end = begin;
    while (end < used && scratch.classes[static_cast<std::size_t>(order[end])] == cls) {
      ++end;
    }
    const std::size_t n = end - begin;
    const std::span<const geometry::Box> boxes(scratch.boxes.data() + begin, n);
    const std::span<const float> scores(scratch.scores.data() + begin, n);
    const geometry::NmsScratch nms_scratch{scratch.nms_order.first(n), scratch.footprints};
    const std::span<std::int32_t> keep = scratch.keep.subspan(kept);
    const geometry::NmsResult nms =
        d.nms == NmsKind::rotated
            ? geometry::nms_bev(boxes, scores, d.nms_iou, {n, post}, nms_scratch, keep)
            : geometry::nms_circle(boxes, scores, d.circle_radius[static_cast<std::size_t>(cls)],
                                   {n, post}, nms_scratch, keep);
    if (nms.status != geometry::Status::ok) {
      result.status = nn::Status::invalid_argument;
      return result;
    }
    for (std::size_t j = 0; j < nms.kept; ++j) {
      keep[j] += static_cast<std::int32_t>(begin);
    }
    kept += nms.kept;
    begin = end;
  }

  // The best post_max over all classes.
  std::span<std::int32_t> keep = scratch.keep.first(kept);
  std::sort(keep.begin(), keep.end(), [&](std::int32_t a, std::int32_t b) {
    const float sa = scratch.scores[static_cast<std::size_t>(a)];
    const float sb = scratch.scores[static_cast<std::size_t>(b)];
    return sa != sb ? sa > sb : a < b;
  });
  const std::size_t count = std::min({kept, post, out.size()});
  for (std::size_t i = 0; i < count; ++i) {
    const auto j = static_cast<std::size_t>(keep[i]);
    out[i] = {scratch.boxes[j], scratch.classes[static_cast<std::size_t>(order[j])],
              scratch.scores[j]};
  }
  result.count = count;
  return result;
}

}  // namespace mixsup::detectors::detail
