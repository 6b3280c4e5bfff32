#pragma once
// Pre-processing: points -> pillars. Rejects non-finite points and points outside the grid,
// assigns each kept point to its pillar, and decorates it with the PointPillars features
//   x, y, z, intensity, x - mean_x, y - mean_y, z - mean_z, x - centre_x, y - centre_y
// (mean over the pillar's kept points, centre of the pillar's cell; x and y are 0 when the
// config's point_features.absolute_xy is off, see config.hpp). Caller memory only, no
// allocation, bounded work: O(points + pillars).

#include <cstdint>
#include <span>

#include "mixsup/detectors/config.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/nn/pillars.hpp"

namespace mixsup::detectors {

struct PillarStats {
  std::int32_t points_in = 0;
  std::int32_t points_kept = 0;
  std::int32_t rejected_non_finite = 0;
  std::int32_t rejected_out_of_range = 0;
  std::int32_t dropped_point_capacity = 0;   // beyond Capacity::max_points
  std::int32_t dropped_pillar_capacity = 0;  // in a new pillar after max_pillars were in use
  std::int32_t pillars = 0;
};

// Sizes (elements) the caller provides; see buffer comments below.
struct PillarBufferSizes {
  std::size_t features = 0;         // floats: max_points * kPointFeatures
  std::size_t pillar_of_point = 0;  // max_points
  std::size_t coords = 0;           // max_pillars
  std::size_t cell_to_pillar = 0;   // grid cells
  std::size_t pillar_sums = 0;      // floats: max_pillars * 4
};
[[nodiscard]] PillarBufferSizes pillar_buffer_sizes(const Config& config) noexcept;

struct PillarBuffers {
  std::span<float> features;                // kept points' rows of kPointFeatures, in input order
  std::span<std::int32_t> pillar_of_point;  // per kept point, pillar_base + its pillar
  std::span<nn::BevCoord> coords;           // per pillar: batch, row (y), column (x)
  // Per grid cell, its pillar or -1. Must be all -1 before the first call (reset_cells does
  // that); pillarize leaves it all -1 again, touching only the cells it used.
  std::span<std::int32_t> cell_to_pillar;
  std::span<float> pillar_sums;  // scratch
};

void reset_cells(std::span<std::int32_t> cell_to_pillar) noexcept;

// Writes rows [0, stats.points_kept) of features and pillar_of_point and [0, stats.pillars) of
// coords. Buffers shorter than pillar_buffer_sizes() (or an unset cell map) give a stats with
// every input point counted as dropped for capacity and nothing written; a hot path never fails.
[[nodiscard]] PillarStats pillarize(const Config& config, std::span<const geometry::Point> points,
                                    PillarBuffers buffers, std::int32_t batch = 0,
                                    std::int32_t pillar_base = 0) noexcept;

}  // namespace mixsup::detectors
