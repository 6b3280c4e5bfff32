#include "mixsup/detectors/anchors.hpp"

#include <algorithm>
#include <cmath>

namespace mixsup::detectors {
namespace {

// As decode.cpp: beyond e^6 a size is garbage, and exp must not overflow.
constexpr float kMaxAnchorLogSize = 6.0F;

}  // namespace

float anchor_yaw(std::int32_t anchor) noexcept {
  return anchor % kAnchorRotations == 0 ? 0.0F : 1.57079633F;
}

geometry::Box anchor_box(const Config& config, std::int32_t row, std::int32_t col,
                         std::int32_t anchor) noexcept {
  const float cell = config.head_cell();
  const BoxSize& size = config.decode.size_prior[static_cast<std::size_t>(
      std::clamp(anchor_class(anchor), 0, kNumClasses - 1))];
  return {
      .x = config.grid.x_min + (static_cast<float>(col) + 0.5F) * cell,
      .y = config.grid.y_min + (static_cast<float>(row) + 0.5F) * cell,
      .z = -config.sensor.mount_height + 0.5F * size[2],
      .l = size[0],
      .w = size[1],
      .h = size[2],
      .yaw = anchor_yaw(anchor),
  };
}

AnchorResiduals encode_residuals(const geometry::Box& a, const geometry::Box& b) noexcept {
  const float diagonal = std::sqrt(a.l * a.l + a.w * a.w);
  return {(b.x - a.x) / diagonal, (b.y - a.y) / diagonal, (b.z - a.z) / a.h, std::log(b.l / a.l),
          std::log(b.w / a.w),    std::log(b.h / a.h),    b.yaw - a.yaw};
}

geometry::Box decode_residuals(const geometry::Box& a,
                               std::span<const float, kAnchorResiduals> r) noexcept {
  const float diagonal = std::sqrt(a.l * a.l + a.w * a.w);
  const auto size = [](float anchor_size, float log_ratio) {
    return anchor_size * std::exp(std::clamp(log_ratio, -kMaxAnchorLogSize, kMaxAnchorLogSize));
  };
  return {
      .x = a.x + r[0] * diagonal,
      .y = a.y + r[1] * diagonal,
      .z = a.z + r[2] * a.h,
      .l = size(a.l, r[3]),
      .w = size(a.w, r[4]),
      .h = size(a.h, r[5]),
      .yaw = geometry::normalize_yaw(a.yaw + r[6]),
  };
}

}  // namespace mixsup::detectors
