#pragma once
// A small grid for tests: 12.8 m x 12.8 m of 0.32 m pillars (40 x 40), head 20 x 20 cells.
#include "mixsup/detectors/config.hpp"

namespace mixsup::detectors::testing {

inline Config small_config() {
  Config c;
  c.grid = {.x_min = 0.0F,
            .x_max = 12.8F,
            .y_min = -6.4F,
            .y_max = 6.4F,
            .z_min = -3.0F,
            .z_max = 1.0F,
            .pillar = 0.32F};
  c.capacity = {.max_points = 64, .max_pillars = 16};
  c.decode.pre_max = 8;
  c.decode.post_max = 4;
  return c;
}

}  // namespace mixsup::detectors::testing
