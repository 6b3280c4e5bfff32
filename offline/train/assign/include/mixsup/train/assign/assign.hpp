#pragma once
// MixSup's center-based label assignment for a CenterPoint head (docs/method.md section 3): every
// object's heatmap peak at its cluster centre, regression only from box labels, read at that
// pixel.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/io/frame.hpp"
#include "mixsup/train/assign/head_geometry.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train {

struct AssignConfig {
  HeadGeometry geometry{};
  // Gaussian radius floor in pixels, indexed by io::ObjectClass (docs/method.md: 3, 2, 2). Cluster
  // labels use exactly this radius.
  std::array<std::int32_t, io::kNumObjectClasses> min_radius = {3, 2, 2};
  double min_overlap = 0.1;  // CornerNet's IoU for the box-label radius (CenterPoint: 0.1)
  // Per class (l, w, h) in metres: the size targets are log(size / prior), as the detector's
  // decode_box inverts them (models/detectors Decode::size_prior). Ones give plain log sizes.
  std::array<std::array<float, 3>, io::kNumObjectClasses> size_prior = {
      {{1.0F, 1.0F, 1.0F}, {1.0F, 1.0F, 1.0F}, {1.0F, 1.0F, 1.0F}}};
};

// Throws AssignError for a bad geometry, a negative min_radius, min_overlap outside (0, 1) or a
// size prior that is not finite and positive.
void validate(const AssignConfig& config);

// The regression target of one box label: written at pixel of the maps.
struct RegressionEntry {
  std::uint32_t pixel = 0;  // row * cols + col
  io::ObjectClass cls = io::ObjectClass::car;
  std::array<float, kNumRegressionChannels> target{};
};

struct Targets {
  std::vector<float> heatmap;      // [rows, cols, 3], in [0, 1]; exactly 1 at each peak pixel
  std::vector<float> regression;   // [rows, cols, 8]; the last box label written at a pixel wins
  std::vector<std::uint8_t> mask;  // [rows, cols]: 1 where a box label's regression sits
  std::vector<RegressionEntry> entries;  // one per box label in the map, in label order
  std::size_t num_peaks = 0;             // boxes + clusters in the map: the focal normaliser
  std::size_t num_box_labels = 0;        // boxes in the map: the L1 normaliser (= entries.size())
  std::size_t skipped_boxes = 0;         // box labels whose peak fell outside the map
  std::size_t skipped_clusters = 0;      // cluster labels whose centre fell outside the map
};

// CenterPoint's gaussian_radius (CornerNet's three cases; the smallest radius r such that a box
// of height x width, shifted by r, still has IoU >= min_overlap with the true one). Not
// truncated here.
[[nodiscard]] double gaussian_radius(double height, double width, double min_overlap) noexcept;

// CenterPoint's draw_umich_gaussian on channel `channel` of an NHWC map: a (2r+1)^2 Gaussian,
// sigma = (2r + 1) / 6, values below DBL_EPSILON zeroed, element-wise max into the map, clipped
// at the borders. The centre pixel gets exactly 1.
void draw_gaussian(std::span<float> map, std::int32_t rows, std::int32_t cols,
                   std::int32_t channels, std::int32_t channel, Pixel centre, std::int32_t radius);

// The radius (pixels) used for a box label of size l x w metres: max(min_radius,
// int(gaussian_radius(l / cell, w / cell, min_overlap))).
[[nodiscard]] std::int32_t box_radius(const AssignConfig& config, io::ObjectClass cls, float l,
                                      float w);

// The targets of one sample. Throws AssignError for an invalid config.
[[nodiscard]] Targets assign(const Sample& sample, const AssignConfig& config);
// The same, reusing out's buffers (no allocation once they are big enough).
void assign(const Sample& sample, const AssignConfig& config, Targets& out);

}  // namespace mixsup::train
