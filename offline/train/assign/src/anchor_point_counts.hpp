#pragma once
// Point counts in every anchor's axis-aligned BEV rectangle in O(1) per anchor, for MixSup's
// box-cluster IoU (docs/method.md section 4). Private to the library.
//
// The anchors of one shape (half extents hx, hy) sit on the head's cell centres, so their left
// edges are one lattice (x_c - hx) and their right edges another (x_c + hx), both of the head's
// spacing. Binning each point on x by how many edges of the two lattices lie at or below it, a
// point is inside [x_c - hx, x_c + hx) exactly when its bin is in [bin(left), bin(right)) (the
// same on y), so a summed-area table over those bins answers every anchor's count with four
// reads: exact, however the rectangles cut the pillar grid. A cluster's points get a table of
// their own over the bins of the cluster's bounding rectangle only.

#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/geometry/point.hpp"

namespace mixsup::train::detail {

// The edges of one axis: cells centred at origin + (i + 0.5) cell, i in [0, n), each spanning
// +- half.
class AnchorEdges {
 public:
  AnchorEdges(double origin, double cell, std::int32_t n, double half) noexcept;
  // Edges at or below v (0 .. 2n); NaN gives 0.
  [[nodiscard]] std::int32_t bin(double v) const noexcept;
  // Whether v lies strictly between the first and the last edge, where a rectangle may hold it.
  [[nodiscard]] bool in_reach(double v) const noexcept { return v >= first_lo_ && v < last_hi_; }
  [[nodiscard]] std::int32_t lo(std::int32_t i) const noexcept {
    return lo_[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] std::int32_t hi(std::int32_t i) const noexcept {
    return hi_[static_cast<std::size_t>(i)];
  }
  [[nodiscard]] std::int32_t bins() const noexcept { return 2 * n_ + 1; }
  [[nodiscard]] std::int32_t cells() const noexcept { return n_; }

 private:
  [[nodiscard]] std::int32_t at_or_below(double first, double v) const noexcept;
  double first_lo_;  // the first left edge
  double first_hi_;  // the first right edge
  double last_hi_;   // the last right edge
  double cell_;
  std::int32_t n_;
  std::vector<std::int32_t> lo_;  // bin(left edge of cell i)
  std::vector<std::int32_t> hi_;  // bin(right edge of cell i)
};

// A summed-area table over a window [x0, x0 + w) x [y0, y0 + h) of (x bin, y bin).
class BinTable {
 public:
  void reset(std::int32_t x0, std::int32_t y0, std::int32_t w, std::int32_t h);
  void add(std::int32_t bx, std::int32_t by) noexcept;  // before finish(); outside: ignored
  void finish() noexcept;
  // Points with bin in [bx0, bx1) x [by0, by1), clipped to the window.
  [[nodiscard]] std::uint32_t count(std::int32_t bx0, std::int32_t bx1, std::int32_t by0,
                                    std::int32_t by1) const noexcept;

 private:
  [[nodiscard]] std::uint32_t prefix(std::int32_t bx, std::int32_t by) const noexcept;
  std::int32_t x0_ = 0;
  std::int32_t y0_ = 0;
  std::int32_t w_ = 0;
  std::int32_t h_ = 0;
  std::vector<std::uint32_t> sat_;  // (w + 1) x (h + 1), row y major
};

// The table of one anchor shape over every frame point in reach of an anchor.
struct AnchorShapeCounts {
  AnchorShapeCounts(const AnchorEdges& x, const AnchorEdges& y,
                    std::span<const geometry::Point> points);
  // Points of the frame inside the rectangle of the anchor at (row, col).
  [[nodiscard]] std::uint32_t in_anchor(std::int32_t row, std::int32_t col) const noexcept {
    return table.count(x.lo(col), x.hi(col), y.lo(row), y.hi(row));
  }
  const AnchorEdges& x;
  const AnchorEdges& y;
  BinTable table;
};

}  // namespace mixsup::train::detail
