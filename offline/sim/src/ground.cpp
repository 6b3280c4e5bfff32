#include <algorithm>
#include <array>
#include <cmath>

#include "mixsup/sim/scene.hpp"

namespace mixsup::sim {
namespace {

float across(const RoadBand& r, float x, float y) noexcept {
  return std::abs((r.along_x ? y : x) - r.centre);
}

bool on_road(const Ground& g, float x, float y) noexcept {
  return std::any_of(g.roads.begin(), g.roads.end(),
                     [&](const RoadBand& r) { return across(r, x, y) <= r.half_width; });
}

// Painted lines: a dashed centre line and solid edge lines, left out where two roads cross.
bool marking_at(const Ground& g, float x, float y) noexcept {
  const RoadBand* only = nullptr;
  for (const RoadBand& r : g.roads) {
    if (across(r, x, y) <= r.half_width) {
      if (only != nullptr) {
        return false;
      }
      only = &r;
    }
  }
  if (only == nullptr) {
    return false;
  }
  constexpr float kHalfLine = 0.06F;
  const float d = across(*only, x, y);
  if (std::abs(d - (only->half_width - 0.35F)) < kHalfLine) {
    return true;
  }
  const float along = only->along_x ? x : y;
  return d < kHalfLine && std::fmod(along + 900.0F, 9.0F) < 3.0F;
}

}  // namespace

Surface surface_at(const Ground& ground, float x, float y) noexcept {
  if (on_road(ground, x, y)) {
    return Surface::road;
  }
  for (const RoadBand& r : ground.roads) {
    if (across(r, x, y) <= r.half_width + r.sidewalk) {
      return Surface::sidewalk;
    }
  }
  return Surface::terrain;
}

float ground_height(const Ground& ground, float x, float y) noexcept {
  const float base = ground.slope_x * x + ground.slope_y * y;
  return surface_at(ground, x, y) == Surface::road ? base : base + ground.curb_height;
}

GroundHit intersect_ground(const Ground& g, const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                           float t_max) noexcept {
  GroundHit hit;
  if (!g.enabled) {
    return hit;
  }
  const float den = d.z() - g.slope_x * d.x() - g.slope_y * d.y();
  const float base = g.slope_x * o.x() + g.slope_y * o.y() - o.z();
  if (den >= 0.0F || base >= 0.0F) {
    return hit;  // looking up the slope or above the horizon, or starting under the road
  }
  const Eigen::Vector3f plane_normal = Eigen::Vector3f(-g.slope_x, -g.slope_y, 1.0F).normalized();
  const float t_road = base / den;
  const float t_top = std::max(0.0F, (base + g.curb_height) / den);
  if (t_top >= t_max) {
    return hit;
  }
  const Eigen::Vector3f p_top = o + t_top * d;
  if (!on_road(g, p_top.x(), p_top.y())) {
    hit.t = t_top;
    hit.surface = surface_at(g, p_top.x(), p_top.y());
    hit.normal = plane_normal;
    return hit;
  }
  // Between the raised level and the road level the ray runs over the road and meets a curb
  // face where it first leaves every road band.
  const float t_end = std::min(t_road, t_max);
  std::array<float, 16> crossings{};
  std::array<const RoadBand*, 16> bands{};
  std::size_t n = 0;
  for (const RoadBand& r : g.roads) {
    const float oq = r.along_x ? o.y() : o.x();
    const float dq = r.along_x ? d.y() : d.x();
    if (dq == 0.0F) {
      continue;
    }
    for (const float line : {r.centre - r.half_width, r.centre + r.half_width}) {
      const float t = (line - oq) / dq;
      if (t > t_top && t < t_end && n < crossings.size()) {
        crossings[n] = t;
        bands[n] = &r;
        ++n;
      }
    }
  }
  // Insertion sort keeps the band beside its crossing (n is at most a handful).
  for (std::size_t i = 1; i < n; ++i) {
    for (std::size_t j = i; j > 0 && crossings[j] < crossings[j - 1]; --j) {
      std::swap(crossings[j], crossings[j - 1]);
      std::swap(bands[j], bands[j - 1]);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p = o + (crossings[i] + 1e-3F) * d;
    if (!on_road(g, p.x(), p.y())) {
      hit.t = crossings[i];
      hit.surface = Surface::sidewalk;
      const float dq = bands[i]->along_x ? d.y() : d.x();
      hit.normal = bands[i]->along_x ? Eigen::Vector3f(0.0F, dq > 0.0F ? -1.0F : 1.0F, 0.0F)
                                     : Eigen::Vector3f(dq > 0.0F ? -1.0F : 1.0F, 0.0F, 0.0F);
      return hit;
    }
  }
  if (t_road < t_max) {
    const Eigen::Vector3f p = o + t_road * d;
    hit.t = t_road;
    hit.surface = Surface::road;
    hit.marking = marking_at(g, p.x(), p.y());
    hit.normal = plane_normal;
  }
  return hit;
}

}  // namespace mixsup::sim
