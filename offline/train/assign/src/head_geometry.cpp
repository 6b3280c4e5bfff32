#include "mixsup/train/assign/head_geometry.hpp"

#include <cmath>
#include <string>

#include "mixsup/train/assign/error.hpp"

namespace mixsup::train {

void validate(const HeadGeometry& g) {
  if (!std::isfinite(g.x_min) || !std::isfinite(g.y_min) || !std::isfinite(g.cell) ||
      !(g.cell > 0.0F)) {
    throw AssignError("head geometry: x_min, y_min must be finite and cell > 0 (cell " +
                      std::to_string(g.cell) + ")");
  }
  if (g.rows <= 0 || g.cols <= 0) {
    throw AssignError("head geometry: rows and cols must be positive (got " +
                      std::to_string(g.rows) + " x " + std::to_string(g.cols) + ")");
  }
}

std::optional<Pixel> pixel_of(const HeadGeometry& g, double x, double y) noexcept {
  const double c = std::floor(g.col_coord(x));
  const double r = std::floor(g.row_coord(y));
  // The comparisons are false for NaN, so a non-finite position is outside too.
  if (!(c >= 0.0 && c < static_cast<double>(g.cols) && r >= 0.0 &&
        r < static_cast<double>(g.rows))) {
    return std::nullopt;
  }
  return Pixel{static_cast<std::int32_t>(r), static_cast<std::int32_t>(c)};
}

}  // namespace mixsup::train
