#pragma once
// Post-processing: head maps -> detections. A candidate is a pixel whose class heatmap is a
// local maximum of its 3 x 3 neighbourhood with a score (sigmoid of the logit) above the
// threshold; the best pre_max candidates by score are decoded into boxes, suppressed per class
// (rotated BEV IoU or CenterPoint's circle), and the best post_max kept. No allocation.

#include <cstdint>
#include <span>

#include "mixsup/detectors/config.hpp"
#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/nms.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::detectors {

struct Detection {
  geometry::Box box{};
  std::int32_t cls = 0;  // io::ObjectClass
  float score = 0.0F;
};

// Every span holds decode_scratch_sizes().candidates entries.
struct DecodeScratch {
  std::span<float> logits;  // candidates as found (a min-heap by logit while collecting)
  std::span<std::int32_t> classes;
  std::span<std::int32_t> pixels;
  std::span<std::int32_t> order;   // candidate slots sorted by class, then score
  std::span<geometry::Box> boxes;  // in `order`
  std::span<float> scores;         // in `order`
  std::span<std::int32_t> nms_order;
  std::span<std::int32_t> keep;
  std::span<geometry::BevFootprint> footprints;
};

struct DecodeScratchSizes {
  std::size_t candidates = 0;  // every span of DecodeScratch holds this many
};
[[nodiscard]] DecodeScratchSizes decode_scratch_sizes(const Config& config) noexcept;

struct DecodeResult {
  nn::Status status = nn::Status::ok;
  std::size_t count = 0;       // detections written, best first
  std::size_t candidates = 0;  // local maxima above the threshold (before the pre_max cut)
};

// heatmap: logits {1, head_h, head_w, kNumClasses}; regression {1, head_h, head_w, 8};
// direction: {1, head_h, head_w, 2} logits where the config has direction_bins 2, else empty.
// out holds up to post_max detections.
[[nodiscard]] DecodeResult decode(const Config& config, nn::ConstTensor heatmap,
                                  nn::ConstTensor regression, nn::ConstTensor direction,
                                  DecodeScratch scratch, std::span<Detection> out) noexcept;
// A model without a direction output.
[[nodiscard]] inline DecodeResult decode(const Config& config, nn::ConstTensor heatmap,
                                         nn::ConstTensor regression, DecodeScratch scratch,
                                         std::span<Detection> out) noexcept {
  return decode(config, heatmap, regression, nn::ConstTensor{}, scratch, out);
}

// SECOND's direction bins: bin 0 holds yaws in [offset, offset + pi), bin 1 the other half
// turn. The offset keeps the bin boundary away from the headings streets have most (0, pi).
inline constexpr float kDirectionOffset = 0.78539816F;  // pi / 4
[[nodiscard]] std::int32_t direction_bin(float yaw) noexcept;
// The yaw of the axis through `yaw` that lies in `bin`, normalised to [-pi, pi).
[[nodiscard]] float with_direction(float yaw, std::int32_t bin) noexcept;

// The box a regression vector at pixel (row, col) stands for when the heatmap's class is cls
// (io::ObjectClass; it picks the size prior). The trainer's targets invert it.
[[nodiscard]] geometry::Box decode_box(const Config& config, std::int32_t cls, std::int32_t row,
                                       std::int32_t col,
                                       std::span<const float, kRegressionChannels> reg) noexcept;

}  // namespace mixsup::detectors
