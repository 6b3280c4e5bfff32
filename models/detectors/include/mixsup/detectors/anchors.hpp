#pragma once
// anchor-pillar's anchors and SECOND's box encoding. Anchor a of head cell (row, col) is centred
// on the cell (x_min + (col + 0.5) cell, y_min + (row + 0.5) cell, -mount_height + h / 2), has
// its class's decode.size_prior as (l, w, h) and yaw 0 or pi / 2 (config.hpp, "anchor-pillar's
// anchors"). The head's channels per cell follow the anchor index: class logit [a], residuals
// [a * 7, a * 7 + 7), direction logits [a * 2, a * 2 + 2).
//
// Residuals (SECOND / OpenPCDet ResidualCoder), d_a = sqrt(l_a^2 + w_a^2) the anchor's BEV
// diagonal: dx / d_a, dy / d_a, dz / h_a, log(l / l_a), log(w / w_a), log(h / h_a), yaw - yaw_a.
// The yaw residual says nothing of the heading's sign beyond the anchor's half turn; the
// direction bins (decode.hpp) fix it.

#include <array>
#include <cstdint>
#include <span>

#include "mixsup/detectors/config.hpp"
#include "mixsup/geometry/box.hpp"

namespace mixsup::detectors {

using AnchorResiduals = std::array<float, kAnchorResiduals>;

[[nodiscard]] constexpr std::int32_t anchor_class(std::int32_t anchor) noexcept {
  return anchor / kAnchorRotations;
}
[[nodiscard]] float anchor_yaw(std::int32_t anchor) noexcept;

// The anchor of index `anchor` (0 .. kAnchorsPerCell - 1) at head cell (row, col).
[[nodiscard]] geometry::Box anchor_box(const Config& config, std::int32_t row, std::int32_t col,
                                       std::int32_t anchor) noexcept;

// SECOND's residuals of `box` against `anchor` (the trainer's targets) and their inverse (the
// decoder's). decode_residuals(a, encode_residuals(a, b)) is b up to float rounding, with the
// yaw normalised to (-pi, pi]; sizes are clamped so a garbage output cannot overflow exp.
[[nodiscard]] AnchorResiduals encode_residuals(const geometry::Box& anchor,
                                               const geometry::Box& box) noexcept;
[[nodiscard]] geometry::Box decode_residuals(const geometry::Box& anchor,
                                             std::span<const float, kAnchorResiduals> r) noexcept;

}  // namespace mixsup::detectors
