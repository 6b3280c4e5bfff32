#pragma once
// A detector-shaped graph (pillar encoder, two-scale backbone, upsampling, concat, a shared conv
// and two heads) with random frozen weights and a random frame of points, for the graph tests.

#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/frozen_graph.hpp"
#include "mixsup/nn/graph.hpp"

#include "nn_reference.hpp"

namespace mixsup::nn::testing {

inline constexpr std::ptrdiff_t kPointC = 9;
inline constexpr std::ptrdiff_t kCanvas = 16;

inline Graph detector_like_graph() {
  Graph g;
  const int pts = g.input("points", kPointC);
  const int pfn = g.linear("pfn", pts, 16);
  const int pmax = g.pillar_max("pillar_max", pfn);
  const int bev = g.scatter_to_bev("scatter", pmax, kCanvas, kCanvas);
  const int b1 = g.conv2d("block1.0", bev, 16, 3, 1);
  const int b2a = g.conv2d("block2.0", b1, 32, 3, 2);
  const int b2b = g.conv2d("block2.1", b2a, 32, 3, 1);
  const int up1 = g.conv_transpose2d("up1", b1, 16, 1);
  const int up2 = g.conv_transpose2d("up2", b2b, 16, 2);
  const int cat = g.concat("concat", {up1, up2});
  const int shared = g.conv2d("shared", cat, 16, 3, 1);
  LayerOptions head;
  head.bias = true;
  head.batch_norm = false;
  head.activation = Activation::none;
  const int hm = g.conv2d("head.heatmap", shared, 3, 1, 1, head);
  const int reg = g.conv2d("head.reg", shared, 8, 1, 1, head);
  g.mark_output(hm);
  g.mark_output(reg);
  return g;
}

inline std::size_t count(const std::vector<std::int64_t>& shape) {
  return std::accumulate(
      shape.begin(), shape.end(), std::size_t{1},
      [](std::size_t a, std::int64_t d) { return a * static_cast<std::size_t>(d); });
}

struct RandomWeights {
  std::vector<ParamSpec> specs;
  std::vector<AlignedBuffer> data;
  std::vector<NamedTensor> named;

  RandomWeights(const Graph& g, std::uint32_t seed) : specs(g.frozen_params()) {
    Rng rng(seed);
    for (const ParamSpec& s : specs) {
      data.push_back(random_buffer(count(s.shape), rng, -0.3, 0.3));
    }
    for (std::size_t i = 0; i < specs.size(); ++i) {
      named.push_back({specs[i].name, data[i].span()});
    }
  }
};

// `points` points in `pillars` pillars on distinct cells of `batch` canvases.
struct RandomFrame {
  AlignedBuffer features;
  std::vector<std::int32_t> pillar_of_point;
  std::vector<BevCoord> coords;
  ConstTensor tensor;
  std::ptrdiff_t pillars = 0;
  std::ptrdiff_t batch = 1;

  RandomFrame(std::ptrdiff_t points, std::ptrdiff_t pillar_count, std::ptrdiff_t batches,
              std::uint32_t seed)
      : pillars(pillar_count), batch(batches) {
    Rng rng(seed);
    features = random_buffer(static_cast<std::size_t>(points * kPointC), rng);
    tensor = cview(features, Shape::matrix(points, kPointC));
    for (std::ptrdiff_t i = 0; i < points; ++i) {
      pillar_of_point.push_back(static_cast<std::int32_t>(i % pillar_count));
    }
    const std::ptrdiff_t cells = kCanvas * kCanvas;
    for (std::ptrdiff_t p = 0; p < pillar_count; ++p) {
      // A stride coprime to the cell count visits distinct cells.
      const std::ptrdiff_t cell = (p * 37) % cells;
      coords.push_back({static_cast<std::int32_t>(p % batches),
                        static_cast<std::int32_t>(cell / kCanvas),
                        static_cast<std::int32_t>(cell % kCanvas)});
    }
  }

  [[nodiscard]] GraphInputs inputs() const {
    return {std::span<const ConstTensor>(&tensor, 1), pillar_of_point, coords, pillars, batch};
  }
};

}  // namespace mixsup::nn::testing
