#pragma once
// Seeded random boxes and points for the geometry tests. std::mt19937 is specified bit for bit,
// and the values are drawn through our own uniform() rather than std::uniform_real_distribution
// (whose output the standard leaves to each library), so every platform sees the same data.

#include <cstdint>
#include <numbers>
#include <random>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"

namespace mixsup::geometry::testing {

class Rng {
 public:
  explicit Rng(std::uint32_t seed) : gen_(seed) {}
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) {
    const double unit = static_cast<double>(gen_() >> 8) / static_cast<double>(1U << 24);
    return lo + (hi - lo) * unit;
  }
  float uniformf(double lo, double hi) { return static_cast<float>(uniform(lo, hi)); }

 private:
  std::mt19937 gen_;
};

inline Box random_box(Rng& rng, double extent = 50.0) {
  return Box{rng.uniformf(-extent, extent),
             rng.uniformf(-extent, extent),
             rng.uniformf(-2.0, 1.0),
             rng.uniformf(0.3, 6.0),
             rng.uniformf(0.3, 3.0),
             rng.uniformf(0.5, 3.0),
             rng.uniformf(-std::numbers::pi, std::numbers::pi)};
}

// A second box near `a`, so that the pair overlaps more often than not.
inline Box nearby_box(Rng& rng, const Box& a) {
  Box b = random_box(rng);
  b.x = a.x + rng.uniformf(-2.5, 2.5);
  b.y = a.y + rng.uniformf(-2.5, 2.5);
  b.z = a.z + rng.uniformf(-1.0, 1.0);
  return b;
}

inline Point random_point(Rng& rng, double extent = 50.0) {
  return Point{rng.uniformf(-extent, extent), rng.uniformf(-extent, extent),
               rng.uniformf(-3.0, 2.0), rng.uniformf(0.0, 1.0)};
}

}  // namespace mixsup::geometry::testing
