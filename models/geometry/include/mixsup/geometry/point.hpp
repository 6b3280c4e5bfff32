#pragma once

namespace mixsup::geometry {

// The point contract of docs/design.md ("Contracts"): float32 x, y, z, intensity, 16 bytes.
struct Point {
  float x;
  float y;
  float z;
  float intensity;
};
static_assert(sizeof(Point) == 16, "a point is 16 bytes on the wire and in memory");

}  // namespace mixsup::geometry
