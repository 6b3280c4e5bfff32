#include "mixsup/detectors/pillarize.hpp"

#include <algorithm>
#include <cmath>

namespace mixsup::detectors {

PillarBufferSizes pillar_buffer_sizes(const Config& config) noexcept {
  const auto points = static_cast<std::size_t>(config.capacity.max_points);
  const auto pillars = static_cast<std::size_t>(config.capacity.max_pillars);
  return {
      .features = points * kPointFeatures,
      .pillar_of_point = points,
      .coords = pillars,
      .cell_to_pillar = static_cast<std::size_t>(config.grid.width()) *
                        static_cast<std::size_t>(config.grid.height()),
      .pillar_sums = pillars * 4,
  };
}

void reset_cells(std::span<std::int32_t> cell_to_pillar) noexcept {
  std::fill(cell_to_pillar.begin(), cell_to_pillar.end(), -1);
}

PillarStats pillarize(const Config& config, std::span<const geometry::Point> points,
                      PillarBuffers buffers, std::int32_t batch,
                      std::int32_t pillar_base) noexcept {
  PillarStats stats;
  stats.points_in = static_cast<std::int32_t>(
      std::min<std::size_t>(points.size(), static_cast<std::size_t>(INT32_MAX)));
  const PillarBufferSizes need = pillar_buffer_sizes(config);
  if (buffers.features.size() < need.features ||
      buffers.pillar_of_point.size() < need.pillar_of_point ||
      buffers.coords.size() < need.coords || buffers.cell_to_pillar.size() < need.cell_to_pillar ||
      buffers.pillar_sums.size() < need.pillar_sums) {
    stats.dropped_point_capacity = stats.points_in;
    return stats;
  }
  const PillarGrid& g = config.grid;
  const bool absolute_xy = config.point_features.absolute_xy;
  const int width = g.width();
  const int height = g.height();
  const float inv = 1.0F / g.pillar;
  const std::int32_t max_points = config.capacity.max_points;
  const std::int32_t max_pillars = config.capacity.max_pillars;
  std::span<std::int32_t> cell_of = buffers.cell_to_pillar;
  std::span<float> sums = buffers.pillar_sums;

  // Pass 1: keep, assign, accumulate. A kept point's local pillar goes to pillar_of_point and
  // its raw coordinates to the first 4 feature columns.
  std::int32_t kept = 0;
  std::int32_t pillars = 0;
  for (std::int32_t i = 0; i < stats.points_in; ++i) {
    const geometry::Point& p = points[static_cast<std::size_t>(i)];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
        !std::isfinite(p.intensity)) {
      ++stats.rejected_non_finite;
      continue;
    }
    if (!(p.x >= g.x_min && p.x < g.x_max && p.y >= g.y_min && p.y < g.y_max && p.z >= g.z_min &&
          p.z < g.z_max)) {
      ++stats.rejected_out_of_range;
      continue;
    }
    if (kept == max_points) {
      ++stats.dropped_point_capacity;
      continue;
    }
    // Clamped: x just below x_max can round up to width in float.
    const int col = std::min(static_cast<int>((p.x - g.x_min) * inv), width - 1);
    const int row = std::min(static_cast<int>((p.y - g.y_min) * inv), height - 1);
    const std::size_t cell = static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(col);
    std::int32_t pillar = cell_of[cell];
    if (pillar < 0) {
      if (pillars == max_pillars) {
        ++stats.dropped_pillar_capacity;
        continue;
      }
      pillar = pillars++;
      cell_of[cell] = pillar;
      buffers.coords[static_cast<std::size_t>(pillar)] = {batch, row, col};
      std::fill_n(sums.begin() + pillar * 4, 4, 0.0F);
    }
    float* s = sums.data() + static_cast<std::ptrdiff_t>(pillar) * 4;
    s[0] += p.x;
    s[1] += p.y;
    s[2] += p.z;
    s[3] += 1.0F;
    float* f = buffers.features.data() + static_cast<std::ptrdiff_t>(kept) * kPointFeatures;
    f[0] = p.x;
    f[1] = p.y;
    f[2] = p.z;
    f[3] = p.intensity;
    buffers.pillar_of_point[static_cast<std::size_t>(kept)] = pillar;
    ++kept;
  }

  // Means, then pass 2 over the kept rows: the decorations, and the global pillar index.
  for (std::int32_t q = 0; q < pillars; ++q) {
    float* s = sums.data() + static_cast<std::ptrdiff_t>(q) * 4;
    const float inv_count = 1.0F / s[3];
    s[0] *= inv_count;
    s[1] *= inv_count;
    s[2] *= inv_count;
  }
  for (std::int32_t i = 0; i < kept; ++i) {
    std::int32_t& pillar = buffers.pillar_of_point[static_cast<std::size_t>(i)];
    const float* s = sums.data() + static_cast<std::ptrdiff_t>(pillar) * 4;
    const nn::BevCoord& c = buffers.coords[static_cast<std::size_t>(pillar)];
    float* f = buffers.features.data() + static_cast<std::ptrdiff_t>(i) * kPointFeatures;
    f[4] = f[0] - s[0];
    f[5] = f[1] - s[1];
    f[6] = f[2] - s[2];
    f[7] = f[0] - (g.x_min + (static_cast<float>(c.x) + 0.5F) * g.pillar);
    f[8] = f[1] - (g.y_min + (static_cast<float>(c.y) + 0.5F) * g.pillar);
    if (!absolute_xy) {
      f[0] = 0.0F;
      f[1] = 0.0F;
    }
    pillar += pillar_base;
  }
  // Leave the cell map as we found it, touching only the cells used.
  for (std::int32_t q = 0; q < pillars; ++q) {
    const nn::BevCoord& c = buffers.coords[static_cast<std::size_t>(q)];
    cell_of[static_cast<std::size_t>(c.y) * static_cast<std::size_t>(width) +
            static_cast<std::size_t>(c.x)] = -1;
  }
  stats.points_kept = kept;
  stats.pillars = pillars;
  return stats;
}

}  // namespace mixsup::detectors
