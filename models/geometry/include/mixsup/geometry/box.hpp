#pragma once
// The box contract of docs/design.md ("Contracts"): LiDAR frame (x forward, y left, z up, metres);
// (x, y, z) is the geometric centre; l lies along the heading, w across it; yaw turns
// counter-clockwise from +x about +z.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace mixsup::geometry {

struct Vec2 {
  float x;
  float y;
};

struct Vec3 {
  float x;
  float y;
  float z;
};

struct Box {
  float x;
  float y;
  float z;
  float l;
  float w;
  float h;
  float yaw;
};

enum class BoxError : std::uint8_t {
  none,
  non_finite,         // a NaN or an infinity in any field
  non_positive_size,  // l, w or h <= 0
};

struct BoxCheck {
  BoxError error = BoxError::none;
  std::size_t index = 0;  // the first offending box of a span
  [[nodiscard]] bool ok() const noexcept { return error == BoxError::none; }
};

// The validating entry point. The other geometry functions assume valid boxes and, given a
// degenerate one, return 0 overlap instead of NaN; callers that take boxes from outside check
// them here first and report describe(error).
[[nodiscard]] BoxError check_box(const Box& box) noexcept;
[[nodiscard]] BoxCheck check_boxes(std::span<const Box> boxes) noexcept;
[[nodiscard]] std::string_view describe(BoxError error) noexcept;

// Wraps an angle to (-pi, pi].
[[nodiscard]] float normalize_yaw(float yaw) noexcept;

// BEV corners in counter-clockwise order, starting at the front-left corner (+l/2, +w/2).
[[nodiscard]] std::array<Vec2, 4> bev_corners(const Box& box) noexcept;

// Bottom face (z - h/2) in bev_corners order, then the top face in the same order.
[[nodiscard]] std::array<Vec3, 8> corners_3d(const Box& box) noexcept;

}  // namespace mixsup::geometry
