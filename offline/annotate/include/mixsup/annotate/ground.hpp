#pragma once
// Which points are ground, so that a cluster drawn with three clicks holds the object and not
// the road under it (the paper's clusters are drawn with the ground removed).

#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/geometry/point.hpp"

namespace mixsup::annotate {

struct GroundConfig {
  float cell = 2.0F;     // BEV cell size (metres)
  float height = 0.25F;  // a point this close above its neighbourhood's lowest point is ground
};

// One flag per point. The lowest point of a cell and its 8 neighbours (a 6 m patch with the
// defaults) stands for the road there: wider than a car, so a car's underside is never taken
// for the road while the road beside it is visible.
[[nodiscard]] std::vector<std::uint8_t> ground_mask(std::span<const geometry::Point> points,
                                                    const GroundConfig& config = {});

}  // namespace mixsup::annotate
