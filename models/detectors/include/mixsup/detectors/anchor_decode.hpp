#pragma once
// anchor-pillar's post-processing: head maps -> detections. Every anchor whose score (sigmoid of
// its class logit) is above the threshold is a candidate (no local-maximum test: neighbouring
// anchors of one object are what NMS is for); the best pre_max by score are decoded from their
// residuals (anchors.hpp), their heading put in the half turn of the direction logits (as
// centerpoint's direction bins, decode.hpp), suppressed per class and the best post_max kept.
// Same scratch and Detection as decode(); no allocation.

#include <span>

#include "mixsup/detectors/config.hpp"
#include "mixsup/detectors/decode.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::detectors {

// classes: logits {1, head_h, head_w, kAnchorsPerCell}; residuals {.., kAnchorsPerCell * 7};
// direction: {.., kAnchorsPerCell * 2}. out holds up to post_max detections.
[[nodiscard]] DecodeResult decode_anchors(const Config& config, nn::ConstTensor classes,
                                          nn::ConstTensor residuals, nn::ConstTensor direction,
                                          DecodeScratch scratch, std::span<Detection> out) noexcept;

}  // namespace mixsup::detectors
