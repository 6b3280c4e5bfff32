#include "mixsup/train/assign/assign.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>

#include "mixsup/train/assign/error.hpp"

#include "bev_index.hpp"

namespace mixsup::train {

void validate(const AssignConfig& config) {
  validate(config.geometry);
  for (std::size_t k = 0; k < config.min_radius.size(); ++k) {
    if (config.min_radius[k] < 0) {
      throw AssignError("assign: min_radius[" + std::to_string(k) +
                        "] = " + std::to_string(config.min_radius[k]) + " is negative");
    }
  }
  if (!(config.min_overlap > 0.0 && config.min_overlap < 1.0)) {
    throw AssignError("assign: min_overlap must lie in (0, 1), got " +
                      std::to_string(config.min_overlap));
  }
  for (const auto& size : config.size_prior) {
    for (float v : size) {
      if (!(v > 0.0F && std::isfinite(v))) {
        throw AssignError("assign: size_prior entries must be finite and > 0, got " +
                          std::to_string(v));
      }
    }
  }
}

double gaussian_radius(double height, double width, double min_overlap) noexcept {
  const double a1 = 1.0;
  const double b1 = height + width;
  const double c1 = width * height * (1.0 - min_overlap) / (1.0 + min_overlap);
  const double r1 = (b1 + std::sqrt(b1 * b1 - 4.0 * a1 * c1)) / 2.0;

  const double a2 = 4.0;
  const double b2 = 2.0 * (height + width);
  const double c2 = (1.0 - min_overlap) * width * height;
  const double r2 = (b2 + std::sqrt(b2 * b2 - 4.0 * a2 * c2)) / 2.0;

  const double a3 = 4.0 * min_overlap;
  const double b3 = -2.0 * min_overlap * (height + width);
  const double c3 = (min_overlap - 1.0) * width * height;
  const double r3 = (b3 + std::sqrt(b3 * b3 - 4.0 * a3 * c3)) / 2.0;
  return std::min({r1, r2, r3});
}

void draw_gaussian(std::span<float> map, std::int32_t rows, std::int32_t cols,
                   std::int32_t channels, std::int32_t channel, Pixel centre, std::int32_t radius) {
  if (rows <= 0 || cols <= 0 || channels <= 0 || channel < 0 || channel >= channels || radius < 0) {
    throw AssignError("draw_gaussian: bad shape " + std::to_string(rows) + "x" +
                      std::to_string(cols) + "x" + std::to_string(channels) + ", channel " +
                      std::to_string(channel) + ", radius " + std::to_string(radius));
  }
  const auto want = static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols) *
                    static_cast<std::size_t>(channels);
  if (map.size() != want) {
    throw AssignError("draw_gaussian: map holds " + std::to_string(map.size()) +
                      " values, shape needs " + std::to_string(want));
  }
  const double diameter = 2.0 * radius + 1.0;
  const double sigma = diameter / 6.0;
  const double inv = 1.0 / (2.0 * sigma * sigma);
  // CenterPoint clips the Gaussian's window to the map (left = min(x, r), right = min(W - x,
  // r + 1), ...); a centre outside the map draws whatever part of the window overlaps.
  const std::int32_t r0 = std::max(centre.row - radius, 0);
  const std::int32_t r1 = std::min(centre.row + radius + 1, rows);
  const std::int32_t c0 = std::max(centre.col - radius, 0);
  const std::int32_t c1 = std::min(centre.col + radius + 1, cols);
  for (std::int32_t r = r0; r < r1; ++r) {
    const double dy = r - centre.row;
    for (std::int32_t c = c0; c < c1; ++c) {
      const double dx = c - centre.col;
      double g = std::exp(-(dx * dx + dy * dy) * inv);
      if (g < DBL_EPSILON) {  // gaussian2D: h[h < eps * h.max()] = 0, h.max() = 1
        g = 0.0;
      }
      const auto i = (static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) +
                      static_cast<std::size_t>(c)) *
                         static_cast<std::size_t>(channels) +
                     static_cast<std::size_t>(channel);
      map[i] = std::max(map[i], static_cast<float>(g));
    }
  }
}

std::int32_t box_radius(const AssignConfig& config, io::ObjectClass cls, float l, float w) {
  const double cell = config.geometry.cell;
  const double r = gaussian_radius(static_cast<double>(l) / cell, static_cast<double>(w) / cell,
                                   config.min_overlap);
  // int(radius) as CenterPoint: truncation toward zero (r >= 0 here).
  const auto truncated = static_cast<std::int32_t>(r);
  return std::max(config.min_radius[static_cast<std::size_t>(cls)], truncated);
}

Targets assign(const Sample& sample, const AssignConfig& config) {
  Targets t;
  assign(sample, config, t);
  return t;
}

void assign(const Sample& sample, const AssignConfig& config, Targets& out) {
  validate(config);
  const HeadGeometry& g = config.geometry;
  const std::size_t pixels = g.pixels();
  out.heatmap.assign(pixels * kNumHeatmapChannels, 0.0F);
  out.regression.assign(pixels * kNumRegressionChannels, 0.0F);
  out.mask.assign(pixels, 0);
  out.entries.clear();
  out.num_peaks = 0;
  out.num_box_labels = 0;
  out.skipped_boxes = 0;
  out.skipped_clusters = 0;

  for (const SampleCluster& c : sample.clusters) {
    const auto px = pixel_of(g, c.centre.x, c.centre.y);
    if (!px) {
      ++out.skipped_clusters;
      continue;
    }
    draw_gaussian(out.heatmap, g.rows, g.cols, kNumHeatmapChannels, static_cast<int>(c.cls), *px,
                  config.min_radius[static_cast<std::size_t>(c.cls)]);
    ++out.num_peaks;
  }

  const detail::BevIndex index(sample.points);
  for (const SampleBox& b : sample.boxes) {
    if (const geometry::BoxError e = geometry::check_box(b.box); e != geometry::BoxError::none) {
      throw AssignError("assign: a box label of frame '" + sample.frame_id +
                        "': " + std::string(geometry::describe(e)));
    }
    // The peak goes where the object's points are, as for a cluster label, so both label kinds
    // teach the same notion of "centre".
    const geometry::Vec3 centre = detail::box_cluster_centre(index, sample.points, b.box);
    const auto px = pixel_of(g, centre.x, centre.y);
    if (!px) {
      ++out.skipped_boxes;
      continue;
    }
    draw_gaussian(out.heatmap, g.rows, g.cols, kNumHeatmapChannels, static_cast<int>(b.cls), *px,
                  box_radius(config, b.cls, b.box.l, b.box.w));
    ++out.num_peaks;
    ++out.num_box_labels;

    RegressionEntry e;
    e.pixel = static_cast<std::uint32_t>(px->row) * static_cast<std::uint32_t>(g.cols) +
              static_cast<std::uint32_t>(px->col);
    e.cls = b.cls;
    // Offsets in cells from the peak pixel's lower corner to the TRUE centre (may exceed 1).
    e.target[kDx] = static_cast<float>(g.col_coord(b.box.x) - px->col);
    e.target[kDy] = static_cast<float>(g.row_coord(b.box.y) - px->row);
    e.target[kZ] = b.box.z;
    const auto& prior = config.size_prior[static_cast<std::size_t>(b.cls)];
    e.target[kLogL] = std::log(b.box.l / prior[0]);
    e.target[kLogW] = std::log(b.box.w / prior[1]);
    e.target[kLogH] = std::log(b.box.h / prior[2]);
    e.target[kSinYaw] = std::sin(b.box.yaw);
    e.target[kCosYaw] = std::cos(b.box.yaw);
    std::copy(
        e.target.begin(), e.target.end(),
        out.regression.begin() + static_cast<std::ptrdiff_t>(e.pixel) * kNumRegressionChannels);
    out.mask[e.pixel] = 1;
    out.entries.push_back(e);
  }
}

}  // namespace mixsup::train
