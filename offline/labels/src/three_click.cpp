#include "mixsup/labels/three_click.hpp"

#include <cmath>

namespace mixsup::labels {
namespace {

struct Frame2 {
  double ox, oy;  // p1
  double ax, ay;  // p0 - p1
  double bx, by;  // p2 - p1
  double det;     // cross(a, b): signed area, its sign the turning direction of the clicks
};

Frame2 frame_of(const ThreeClicks& c) noexcept {
  Frame2 f{};
  f.ox = c.p1.x;
  f.oy = c.p1.y;
  f.ax = static_cast<double>(c.p0.x) - f.ox;
  f.ay = static_cast<double>(c.p0.y) - f.oy;
  f.bx = static_cast<double>(c.p2.x) - f.ox;
  f.by = static_cast<double>(c.p2.y) - f.oy;
  f.det = f.ax * f.by - f.ay * f.bx;
  return f;
}

// A sliver thinner than this (in square metres) spans no area a person could mean.
constexpr double kMinArea = 1e-9;

bool inside(const Frame2& f, double x, double y) noexcept {
  const double dx = x - f.ox;
  const double dy = y - f.oy;
  // Cramer's rule for d = a * s + b * t; dividing by det makes either click order work.
  const double s = (dx * f.by - dy * f.bx) / f.det;
  const double t = (f.ax * dy - f.ay * dx) / f.det;
  return s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0;
}

}  // namespace

bool in_parallelogram(const ThreeClicks& clicks, float x, float y) noexcept {
  const Frame2 f = frame_of(clicks);
  if (std::fabs(f.det) < kMinArea) {
    return false;
  }
  return inside(f, x, y);
}

std::vector<std::uint32_t> points_in_parallelogram(std::span<const geometry::Point> points,
                                                   const ThreeClicks& clicks) {
  std::vector<std::uint32_t> ids;
  const Frame2 f = frame_of(clicks);
  if (std::fabs(f.det) < kMinArea) {
    return ids;
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (inside(f, points[i].x, points[i].y)) {
      ids.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return ids;
}

ThreeClicks simulate_clicks(const geometry::Box& truth, const ClickNoise& noise, Rng& rng) {
  geometry::Box aim = truth;
  aim.l += 2.0F * noise.margin;
  aim.w += 2.0F * noise.margin;
  const auto corners = geometry::bev_corners(aim);
  const auto k = static_cast<std::size_t>(uniform_index(rng, 4));
  const bool counter_clockwise = uniform_index(rng, 2) == 0;
  const std::size_t next = (k + 1) % 4;
  const std::size_t prev = (k + 3) % 4;
  ThreeClicks c{corners[counter_clockwise ? prev : next], corners[k],
                corners[counter_clockwise ? next : prev]};
  const double sigma = noise.sigma;
  for (geometry::Vec2* p : {&c.p0, &c.p1, &c.p2}) {
    p->x = static_cast<float>(p->x + sigma * standard_normal(rng));
    p->y = static_cast<float>(p->y + sigma * standard_normal(rng));
  }
  return c;
}

}  // namespace mixsup::labels
