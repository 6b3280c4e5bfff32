#include "mixsup/detectors/anchor_decode.hpp"

#include <algorithm>
#include <cmath>

#include "mixsup/detectors/anchors.hpp"

#include "suppress.hpp"

namespace mixsup::detectors {
namespace {

float anchor_sigmoid(float x) noexcept {
  return x >= 0.0F ? 1.0F / (1.0F + std::exp(-x)) : std::exp(x) / (1.0F + std::exp(x));
}

bool anchor_shape_is(const nn::Shape& s, std::ptrdiff_t h, std::ptrdiff_t w,
                     std::ptrdiff_t c) noexcept {
  return s.n == 1 && s.h == h && s.w == w && s.c == c;
}

}  // namespace

DecodeResult decode_anchors(const Config& config, nn::ConstTensor classes,
                            nn::ConstTensor residuals, nn::ConstTensor direction,
                            DecodeScratch scratch, std::span<Detection> out) noexcept {
  DecodeResult result;
  const std::ptrdiff_t h = config.head_height();
  const std::ptrdiff_t w = config.head_width();
  if (!anchor_shape_is(classes.shape(), h, w, kAnchorsPerCell) ||
      !anchor_shape_is(residuals.shape(), h, w, kAnchorsPerCell * kAnchorResiduals) ||
      !anchor_shape_is(direction.shape(), h, w, kAnchorsPerCell * 2)) {
    result.status = nn::Status::shape_mismatch;
    return result;
  }
  const std::size_t cap = decode_scratch_sizes(config).candidates;
  if (scratch.logits.size() < cap || scratch.classes.size() < cap || scratch.pixels.size() < cap ||
      scratch.order.size() < cap || scratch.boxes.size() < cap || scratch.scores.size() < cap ||
      scratch.nms_order.size() < cap || scratch.keep.size() < cap ||
      scratch.footprints.size() < cap) {
    result.status = nn::Status::scratch_too_small;
    return result;
  }

  // The best `cap` anchors above the threshold in a min-heap of slots, compared on logits (no
  // exp per anchor); `pixels` holds the anchor's flat index (cell * kAnchorsPerCell + anchor),
  // and ties go to the lower index.
  const float p = config.decode.score_threshold;
  const float threshold = std::log(p / (1.0F - p));
  const float* logit = classes.data();
  std::span<std::int32_t> heap = scratch.order;
  std::size_t used = 0;
  const auto worse = [&](std::int32_t a, std::int32_t b) {  // heap order: min at the front
    const auto sa = static_cast<std::size_t>(a);
    const auto sb = static_cast<std::size_t>(b);
    if (scratch.logits[sa] != scratch.logits[sb]) {
      return scratch.logits[sa] > scratch.logits[sb];
    }
    return scratch.pixels[sa] < scratch.pixels[sb];
  };
  const std::ptrdiff_t anchors = h * w * kAnchorsPerCell;
  for (std::ptrdiff_t i = 0; i < anchors; ++i) {
    const float v = logit[i];
    if (!(v > threshold)) {
      continue;
    }
    ++result.candidates;
    std::size_t slot = used;
    if (used == cap) {
      const auto worst = static_cast<std::size_t>(heap[0]);
      if (!(v > scratch.logits[worst])) {
        continue;
      }
      std::pop_heap(heap.begin(), heap.begin() + static_cast<std::ptrdiff_t>(used), worse);
      slot = worst;
      --used;
    }
    scratch.logits[slot] = v;
    scratch.classes[slot] = anchor_class(static_cast<std::int32_t>(i % kAnchorsPerCell));
    scratch.pixels[slot] = static_cast<std::int32_t>(i);
    heap[used++] = static_cast<std::int32_t>(slot);
    std::push_heap(heap.begin(), heap.begin() + static_cast<std::ptrdiff_t>(used), worse);
  }

  std::span<std::int32_t> order = scratch.order.first(used);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    const auto sa = static_cast<std::size_t>(a);
    const auto sb = static_cast<std::size_t>(b);
    if (scratch.classes[sa] != scratch.classes[sb]) {
      return scratch.classes[sa] < scratch.classes[sb];
    }
    return worse(a, b);  // the heap's "worse" is "better" for a descending sort
  });
  const float* res = residuals.data();
  const float* dir = direction.data();
  for (std::size_t i = 0; i < used; ++i) {
    const std::int32_t flat = scratch.pixels[static_cast<std::size_t>(order[i])];
    const std::int32_t cell = flat / kAnchorsPerCell;
    const std::int32_t a = flat % kAnchorsPerCell;
    const geometry::Box anchor = anchor_box(config, cell / static_cast<std::int32_t>(w),
                                            cell % static_cast<std::int32_t>(w), a);
    const std::span<const float, kAnchorResiduals> r(
        res + static_cast<std::ptrdiff_t>(flat) * kAnchorResiduals, kAnchorResiduals);
    scratch.boxes[i] = decode_residuals(anchor, r);
    const float* d = dir + static_cast<std::ptrdiff_t>(flat) * 2;
    scratch.boxes[i].yaw = with_direction(scratch.boxes[i].yaw, d[1] > d[0] ? 1 : 0);
    scratch.scores[i] = anchor_sigmoid(scratch.logits[static_cast<std::size_t>(order[i])]);
  }
  return detail::suppress_per_class(config.decode, scratch, order, result, out);
}

}  // namespace mixsup::detectors
