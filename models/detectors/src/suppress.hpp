#pragma once
// The last stage both decoders share: per-class NMS over candidates already decoded in class
// order, then the best post_max over all classes. Private to the library.

#include <cstdint>
#include <span>

#include "mixsup/detectors/decode.hpp"

namespace mixsup::detectors::detail {

// order[i] is the candidate slot of scratch.boxes[i] / scratch.scores[i] (sorted by class, then
// best first); scratch.classes is indexed by slot. Writes result.count (or result.status).
[[nodiscard]] DecodeResult suppress_per_class(const Decode& d, const DecodeScratch& scratch,
                                              std::span<const std::int32_t> order,
                                              DecodeResult result,
                                              std::span<Detection> out) noexcept;

}  // namespace mixsup::detectors::detail
