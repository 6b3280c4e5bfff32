#include "mixsup/geometry/box.hpp"

#include <cmath>
#include <numbers>

namespace mixsup::geometry {

BoxError check_box(const Box& box) noexcept {
  const float fields[] = {box.x, box.y, box.z, box.l, box.w, box.h, box.yaw};
  for (const float f : fields) {
    if (!std::isfinite(f)) {
      return BoxError::non_finite;
    }
  }
  if (!(box.l > 0.0F && box.w > 0.0F && box.h > 0.0F)) {
    return BoxError::non_positive_size;
  }
  return BoxError::none;
}

BoxCheck check_boxes(std::span<const Box> boxes) noexcept {
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (const BoxError e = check_box(boxes[i]); e != BoxError::none) {
      return {e, i};
    }
  }
  return {};
}

std::string_view describe(BoxError error) noexcept {
  switch (error) {
    case BoxError::none:
      return "valid box";
    case BoxError::non_finite:
      return "box has a NaN or infinite field";
    case BoxError::non_positive_size:
      return "box has a length, width or height <= 0";
  }
  return "unknown box error";
}

float normalize_yaw(float yaw) noexcept {
  constexpr float kPiF = std::numbers::pi_v<float>;
  // (-pi_f, pi_f] is how float spells (-pi, pi]: keep such values exactly as they are, even
  // pi_f itself, which is a hair above the true pi.
  if (yaw > -kPiF && yaw <= kPiF) {
    return yaw;
  }
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double r = std::remainder(static_cast<double>(yaw), kTwoPi);  // [-pi, pi]
  if (r <= -std::numbers::pi) {
    r += kTwoPi;
  }
  auto out = static_cast<float>(r);
  // Rounding to float can land on -pi_f, which stands for -pi: fold it onto +pi_f.
  if (out <= -kPiF) {
    out = kPiF;
  }
  return out;
}

std::array<Vec2, 4> bev_corners(const Box& box) noexcept {
  const float c = std::cos(box.yaw);
  const float s = std::sin(box.yaw);
  const float hl = 0.5F * box.l;
  const float hw = 0.5F * box.w;
  // Local corners (+l, +w), (-l, +w), (-l, -w), (+l, -w) are counter-clockwise.
  const float lx[4] = {hl, -hl, -hl, hl};
  const float ly[4] = {hw, hw, -hw, -hw};
  std::array<Vec2, 4> out{};
  for (int i = 0; i < 4; ++i) {
    out[static_cast<std::size_t>(i)] = {box.x + c * lx[i] - s * ly[i],
                                        box.y + s * lx[i] + c * ly[i]};
  }
  return out;
}

std::array<Vec3, 8> corners_3d(const Box& box) noexcept {
  const std::array<Vec2, 4> bev = bev_corners(box);
  const float z0 = box.z - 0.5F * box.h;
  const float z1 = box.z + 0.5F * box.h;
  std::array<Vec3, 8> out{};
  for (std::size_t i = 0; i < 4; ++i) {
    out[i] = {bev[i].x, bev[i].y, z0};
    out[i + 4] = {bev[i].x, bev[i].y, z1};
  }
  return out;
}

}  // namespace mixsup::geometry
