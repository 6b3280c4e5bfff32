#pragma once
// The three-click protocol (docs/method.md section 2): three coarse clicks in bird's-eye view are
// three corners of a parallelogram, p1 the corner the other two share (edges p1->p0 and
// p1->p2); the points inside it, at any height, form the cluster.

#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/labels/random.hpp"

namespace mixsup::labels {

struct ThreeClicks {
  geometry::Vec2 p0;
  geometry::Vec2 p1;  // the shared corner
  geometry::Vec2 p2;
};

// Closed test: q = p1 + a (p0 - p1) + b (p2 - p1) with a, b in [0, 1]. Either click order
// (clockwise or not) gives the same region. Collinear clicks span no area and hold no point.
[[nodiscard]] bool in_parallelogram(const ThreeClicks& clicks, float x, float y) noexcept;

// Ids of the points inside the parallelogram, ascending.
[[nodiscard]] std::vector<std::uint32_t> points_in_parallelogram(
    std::span<const geometry::Point> points, const ThreeClicks& clicks);

// How the simulated annotator misses: it aims at the box corners pushed `margin` metres outward
// (people click just outside an object) and lands off by N(0, sigma^2) per axis. These are
// mixsup's choices; the paper gives no click model.
struct ClickNoise {
  float margin = 0.1F;
  float sigma = 0.05F;

  friend bool operator==(const ClickNoise&, const ClickNoise&) = default;
};

// Three clicks around the true box: a random corner as p1 and its two neighbours as p0, p2, in a
// random turning direction, each with click noise.
[[nodiscard]] ThreeClicks simulate_clicks(const geometry::Box& truth, const ClickNoise& noise,
                                          Rng& rng);

}  // namespace mixsup::labels
