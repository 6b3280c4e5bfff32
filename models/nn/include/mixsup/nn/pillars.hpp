#pragma once
// The two pillar-specific layers of a PointPillars encoder: max over the points of each pillar,
// and scatter of pillar features into the BEV canvas.
//
// Points come as a flat list, [points, c] with the pillar index of each point, rather than a
// dense [pillars, max_points, c] block with counts: the linear + batch norm + ReLU before the
// max then run on real points only (no padded rows costing compute), the training-form batch
// norm sees no padding in its statistics, and a pillar is not capped at max_points.

#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/nn/plan.hpp"
#include "mixsup/nn/status.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn {

// out[p, ch] = max over points i with pillar_of_point[i] == p of features[i, ch]; a pillar
// without points gets 0 (so does a channel whose maximum is -inf). pillar_of_point[i] == -1
// drops point i. argmax, when not empty ([pillars * c]), receives the winning point index per
// (pillar, channel), -1 for empty pillars: what backward routes the gradient through. Ties go
// to the lowest point index.
[[nodiscard]] LayerPlan plan_pillar_max(Shape point_features, std::ptrdiff_t pillars) noexcept;
[[nodiscard]] Status pillar_max(ConstTensor point_features,
                                std::span<const std::int32_t> pillar_of_point, Tensor output,
                                std::span<std::int32_t> argmax = {}) noexcept;

// Canvas cell of a pillar: image in the batch, row (y) and column (x) of the NHWC canvas.
struct BevCoord {
  std::int32_t batch = 0;
  std::int32_t y = 0;
  std::int32_t x = 0;
};

// Zeroes the canvas [n, h, w, c] and writes row p of pillar_features [pillars, c] at coords[p].
// All coordinates are checked before anything is written. The pillarisation guarantees one
// pillar per cell; if two share a cell the later one wins.
[[nodiscard]] LayerPlan plan_scatter_to_bev(Shape pillar_features, std::ptrdiff_t batch,
                                            std::ptrdiff_t height, std::ptrdiff_t width) noexcept;
[[nodiscard]] Status scatter_to_bev(ConstTensor pillar_features, std::span<const BevCoord> coords,
                                    Tensor canvas) noexcept;

}  // namespace mixsup::nn
