#include "mixsup/detectors/decode.hpp"

#include <algorithm>
#include <cmath>

#include "suppress.hpp"

namespace mixsup::detectors {
namespace {

// Sizes regress as logs; beyond e^6 (403 m) a box is garbage, and exp must not overflow.
constexpr float kMaxLogSize = 6.0F;

float sigmoid(float x) noexcept {
  return x >= 0.0F ? 1.0F / (1.0F + std::exp(-x)) : std::exp(x) / (1.0F + std::exp(x));
}

bool shape_is(const nn::Shape& s, std::ptrdiff_t h, std::ptrdiff_t w, std::ptrdiff_t c) noexcept {
  return s.n == 1 && s.h == h && s.w == w && s.c == c;
}

}  // namespace

DecodeScratchSizes decode_scratch_sizes(const Config& config) noexcept {
  return {.candidates = static_cast<std::size_t>(config.decode.pre_max)};
}

geometry::Box decode_box(const Config& config, std::int32_t cls, std::int32_t row, std::int32_t col,
                         std::span<const float, kRegressionChannels> reg) noexcept {
  const float cell = config.head_cell();
  const BoxSize& prior =
      config.decode.size_prior[static_cast<std::size_t>(std::clamp(cls, 0, kNumClasses - 1))];
  const auto size = [&](float log_size, float prior_size) {
    return prior_size * std::exp(std::clamp(log_size, -kMaxLogSize, kMaxLogSize));
  };
  return {
      .x = config.grid.x_min + (static_cast<float>(col) + reg[0]) * cell,
      .y = config.grid.y_min + (static_cast<float>(row) + reg[1]) * cell,
      .z = reg[2],
      .l = size(reg[3], prior[0]),
      .w = size(reg[4], prior[1]),
      .h = size(reg[5], prior[2]),
      .yaw = geometry::normalize_yaw(std::atan2(reg[6], reg[7])),
  };
}

std::int32_t direction_bin(float yaw) noexcept {
  constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
  double a = std::fmod(static_cast<double>(yaw) - kDirectionOffset, kTwoPi);
  if (a < 0.0) {
    a += kTwoPi;
  }
  return a < 0.5 * kTwoPi ? 0 : 1;
}

float with_direction(float yaw, std::int32_t bin) noexcept {
  constexpr double kPi = 3.14159265358979323846;
  double a = std::fmod(static_cast<double>(yaw) - kDirectionOffset, kPi);
  if (a < 0.0) {
    a += kPi;
  }
  return geometry::normalize_yaw(static_cast<float>(a + kDirectionOffset + (bin == 1 ? kPi : 0.0)));
}

DecodeResult decode(const Config& config, nn::ConstTensor heatmap, nn::ConstTensor regression,
                    nn::ConstTensor direction, DecodeScratch scratch,
                    std::span<Detection> out) noexcept {
  DecodeResult result;
  const std::ptrdiff_t h = config.head_height();
  const std::ptrdiff_t w = config.head_width();
  const bool has_direction = config.backbone.direction_bins == 2;
  if (!shape_is(heatmap.shape(), h, w, kNumClasses) ||
      !shape_is(regression.shape(), h, w, kRegressionChannels) ||
      (has_direction && !shape_is(direction.shape(), h, w, 2))) {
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

  // Collect local maxima above the threshold, keeping the best `cap` in a min-heap of slots.
  // Comparing logits avoids an exp per pixel; ties between neighbours go to the lower index.
  const float p = config.decode.score_threshold;
  const float threshold = std::log(p / (1.0F - p));
  const float* hm = heatmap.data();
  std::span<std::int32_t> heap = scratch.order;
  std::size_t used = 0;
  const auto worse = [&](std::int32_t a, std::int32_t b) {  // heap order: min at the front
    const auto sa = static_cast<std::size_t>(a);
    const auto sb = static_cast<std::size_t>(b);
    if (scratch.logits[sa] != scratch.logits[sb]) {
      return scratch.logits[sa] > scratch.logits[sb];
    }
    return scratch.pixels[sa] * kNumClasses + scratch.classes[sa] <
           scratch.pixels[sb] * kNumClasses + scratch.classes[sb];
  };
  for (std::ptrdiff_t r = 0; r < h; ++r) {
    for (std::ptrdiff_t c = 0; c < w; ++c) {
      for (int k = 0; k < kNumClasses; ++k) {
        const std::ptrdiff_t at = (r * w + c) * kNumClasses + k;
        const float v = hm[at];
        if (!(v > threshold)) {
          continue;
        }
        bool peak = true;
        for (std::ptrdiff_t dr = -1; dr <= 1 && peak; ++dr) {
          for (std::ptrdiff_t dc = -1; dc <= 1; ++dc) {
            const std::ptrdiff_t rr = r + dr;
            const std::ptrdiff_t cc = c + dc;
            if ((dr == 0 && dc == 0) || rr < 0 || rr >= h || cc < 0 || cc >= w) {
              continue;
            }
            const std::ptrdiff_t other = (rr * w + cc) * kNumClasses + k;
            if (hm[other] > v || (hm[other] == v && other < at)) {
              peak = false;
              break;
            }
          }
        }
        if (!peak) {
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
        scratch.classes[slot] = k;
        scratch.pixels[slot] = static_cast<std::int32_t>(r * w + c);
        heap[used++] = static_cast<std::int32_t>(slot);
        std::push_heap(heap.begin(), heap.begin() + static_cast<std::ptrdiff_t>(used), worse);
      }
    }
  }

  // Order the slots by class, then best first, and decode them into that order.
  std::span<std::int32_t> order = scratch.order.first(used);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    const auto sa = static_cast<std::size_t>(a);
    const auto sb = static_cast<std::size_t>(b);
    if (scratch.classes[sa] != scratch.classes[sb]) {
      return scratch.classes[sa] < scratch.classes[sb];
    }
    return worse(a, b);  // the heap's "worse" is "better" for a descending sort
  });
  const float* reg = regression.data();
  for (std::size_t i = 0; i < used; ++i) {
    const auto slot = static_cast<std::size_t>(order[i]);
    const std::int32_t pixel = scratch.pixels[slot];
    const std::span<const float, kRegressionChannels> v(
        reg + static_cast<std::ptrdiff_t>(pixel) * kRegressionChannels, kRegressionChannels);
    scratch.boxes[i] =
        decode_box(config, scratch.classes[slot], pixel / static_cast<std::int32_t>(w),
                   pixel % static_cast<std::int32_t>(w), v);
    if (has_direction) {
      const float* dir = direction.data() + static_cast<std::ptrdiff_t>(pixel) * 2;
      scratch.boxes[i].yaw = with_direction(scratch.boxes[i].yaw, dir[1] > dir[0] ? 1 : 0);
    }
    scratch.scores[i] = sigmoid(scratch.logits[slot]);
  }

  return detail::suppress_per_class(config.decode, scratch, order, result, out);
}

}  // namespace mixsup::detectors
