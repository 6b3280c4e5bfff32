#include "bev_index.hpp"

#include <limits>

namespace mixsup::train::detail {

BevIndex::BevIndex(std::span<const geometry::Point> points) : points_(points) {
  double lo_x = std::numeric_limits<double>::infinity();
  double lo_y = lo_x;
  double hi_x = -lo_x;
  double hi_y = -lo_x;
  for (const geometry::Point& p : points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
      lo_x = std::min(lo_x, static_cast<double>(p.x));
      hi_x = std::max(hi_x, static_cast<double>(p.x));
      lo_y = std::min(lo_y, static_cast<double>(p.y));
      hi_y = std::max(hi_y, static_cast<double>(p.y));
    }
  }
  if (!(lo_x <= hi_x)) {
    return;  // no finite point
  }
  // 1 m cells; coarser when outliers spread the points so far that the grid would be huge.
  constexpr double kMaxCellsPerAxis = 2048.0;
  cell_ = std::max({1.0, (hi_x - lo_x) / kMaxCellsPerAxis, (hi_y - lo_y) / kMaxCellsPerAxis});
  x0_ = lo_x;
  y0_ = lo_y;
  nx_ = static_cast<std::int32_t>(std::floor((hi_x - lo_x) / cell_)) + 1;
  ny_ = static_cast<std::int32_t>(std::floor((hi_y - lo_y) / cell_)) + 1;
  const auto cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  std::vector<std::uint32_t> cell_of(points.size(), std::numeric_limits<std::uint32_t>::max());
  start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const geometry::Point& p = points[i];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) {
      continue;
    }
    const auto cx = std::min(static_cast<std::int32_t>((p.x - x0_) / cell_), nx_ - 1);
    const auto cy = std::min(static_cast<std::int32_t>((p.y - y0_) / cell_), ny_ - 1);
    const auto cell = static_cast<std::uint32_t>(cy * nx_ + cx);
    cell_of[i] = cell;
    ++start_[cell + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) {
    start_[c + 1] += start_[c];
  }
  order_.resize(start_[cells]);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (cell_of[i] != std::numeric_limits<std::uint32_t>::max()) {
      order_[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
    }
  }
}

}  // namespace mixsup::train::detail
