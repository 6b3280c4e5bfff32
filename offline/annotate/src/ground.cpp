#include "mixsup/annotate/ground.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace mixsup::annotate {
namespace {

std::int64_t cell_key(std::int64_t cx, std::int64_t cy) {
  return (cx << 32) ^ (cy & 0xffffffff);
}

}  // namespace

std::vector<std::uint8_t> ground_mask(std::span<const geometry::Point> points,
                                      const GroundConfig& config) {
  std::unordered_map<std::int64_t, float> lowest;
  const auto cell_of = [&](float v) {
    return static_cast<std::int64_t>(std::floor(v / config.cell));
  };
  for (const auto& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      continue;
    }
    const auto key = cell_key(cell_of(p.x), cell_of(p.y));
    auto [it, inserted] = lowest.try_emplace(key, p.z);
    if (!inserted) {
      it->second = std::min(it->second, p.z);
    }
  }
  std::vector<std::uint8_t> mask(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      continue;
    }
    const std::int64_t cx = cell_of(p.x);
    const std::int64_t cy = cell_of(p.y);
    float floor_z = std::numeric_limits<float>::max();
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        if (const auto it = lowest.find(cell_key(cx + dx, cy + dy)); it != lowest.end()) {
          floor_z = std::min(floor_z, it->second);
        }
      }
    }
    mask[i] = p.z < floor_z + config.height ? 1 : 0;
  }
  return mask;
}

}  // namespace mixsup::annotate
