#include "anchor_point_counts.hpp"

#include <algorithm>
#include <cmath>

namespace mixsup::train::detail {

AnchorEdges::AnchorEdges(double origin, double cell, std::int32_t n, double half) noexcept
    : first_lo_(origin + 0.5 * cell - half),
      first_hi_(origin + 0.5 * cell + half),
      last_hi_(origin + (static_cast<double>(n) - 0.5) * cell + half),
      cell_(cell),
      n_(n),
      lo_(static_cast<std::size_t>(n)),
      hi_(static_cast<std::size_t>(n)) {
  // An edge's own bin from the same arithmetic as a point's, so a point on an edge falls on
  // the side the comparison puts the edge.
  for (std::int32_t i = 0; i < n; ++i) {
    const double centre = origin + (static_cast<double>(i) + 0.5) * cell;
    lo_[static_cast<std::size_t>(i)] = bin(centre - half);
    hi_[static_cast<std::size_t>(i)] = bin(centre + half);
  }
}

std::int32_t AnchorEdges::at_or_below(double first, double v) const noexcept {
  const double k = std::floor((v - first) / cell_) + 1.0;
  if (!(k > 0.0)) {  // also NaN
    return 0;
  }
  return k >= static_cast<double>(n_) ? n_ : static_cast<std::int32_t>(k);
}

std::int32_t AnchorEdges::bin(double v) const noexcept {
  return at_or_below(first_lo_, v) + at_or_below(first_hi_, v);
}

void BinTable::reset(std::int32_t x0, std::int32_t y0, std::int32_t w, std::int32_t h) {
  x0_ = x0;
  y0_ = y0;
  w_ = w;
  h_ = h;
  sat_.assign(static_cast<std::size_t>(w + 1) * static_cast<std::size_t>(h + 1), 0U);
}

void BinTable::add(std::int32_t bx, std::int32_t by) noexcept {
  const std::int32_t x = bx - x0_;
  const std::int32_t y = by - y0_;
  if (x < 0 || x >= w_ || y < 0 || y >= h_) {
    return;
  }
  ++sat_[static_cast<std::size_t>(y + 1) * static_cast<std::size_t>(w_ + 1) +
         static_cast<std::size_t>(x + 1)];
}

void BinTable::finish() noexcept {
  const auto stride = static_cast<std::size_t>(w_ + 1);
  for (std::size_t y = 1; y <= static_cast<std::size_t>(h_); ++y) {
    std::uint32_t row = 0;
    for (std::size_t x = 1; x <= static_cast<std::size_t>(w_); ++x) {
      row += sat_[y * stride + x];
      sat_[y * stride + x] = sat_[(y - 1) * stride + x] + row;
    }
  }
}

std::uint32_t BinTable::prefix(std::int32_t bx, std::int32_t by) const noexcept {
  const std::int32_t x = std::clamp(bx - x0_, 0, w_);
  const std::int32_t y = std::clamp(by - y0_, 0, h_);
  return sat_[static_cast<std::size_t>(y) * static_cast<std::size_t>(w_ + 1) +
              static_cast<std::size_t>(x)];
}

std::uint32_t BinTable::count(std::int32_t bx0, std::int32_t bx1, std::int32_t by0,
                              std::int32_t by1) const noexcept {
  if (bx1 <= bx0 || by1 <= by0) {
    return 0;
  }
  return prefix(bx1, by1) - prefix(bx0, by1) - prefix(bx1, by0) + prefix(bx0, by0);
}

AnchorShapeCounts::AnchorShapeCounts(const AnchorEdges& xe, const AnchorEdges& ye,
                                     std::span<const geometry::Point> points)
    : x(xe), y(ye) {
  table.reset(0, 0, x.bins(), y.bins());
  // Points beyond every rectangle (most of a frame lies outside the grid) are not binned.
  for (const geometry::Point& p : points) {
    if (x.in_reach(p.x) && y.in_reach(p.y)) {
      table.add(x.bin(p.x), y.bin(p.y));
    }
  }
  table.finish();
}

}  // namespace mixsup::train::detail
