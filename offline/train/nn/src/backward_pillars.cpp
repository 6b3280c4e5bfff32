#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "mixsup/train/backward.hpp"

#include "check.hpp"

namespace mixsup::train {

void pillar_max_backward(std::span<const std::int32_t> argmax, nn::ConstTensor grad_out,
                         nn::Tensor grad_in) {
  constexpr std::string_view kLayer = "pillar_max_backward";
  const std::ptrdiff_t pillars = grad_out.rows();
  const std::ptrdiff_t c = grad_out.c();
  const std::ptrdiff_t points = grad_in.rows();
  detail::require_size(kLayer, "argmax", argmax.size(), grad_out.size());
  detail::require_shape(kLayer, "grad_in", grad_in.shape(), nn::Shape::matrix(points, c));
  std::fill(grad_in.data(), grad_in.data() + grad_in.size(), 0.0F);
  for (std::ptrdiff_t p = 0; p < pillars; ++p) {
    for (std::ptrdiff_t ch = 0; ch < c; ++ch) {
      const std::int32_t winner = argmax[static_cast<std::size_t>(p * c + ch)];
      if (winner < 0) {
        continue;  // empty pillar: its 0 does not depend on any point
      }
      if (winner >= points) {
        throw TrainError("pillar_max_backward: argmax " + std::to_string(winner) + " outside the " +
                         std::to_string(points) + " points");
      }
      grad_in.data()[winner * c + ch] += grad_out.data()[p * c + ch];
    }
  }
}

void scatter_to_bev_backward(std::span<const nn::BevCoord> coords, nn::ConstTensor grad_canvas,
                             nn::Tensor grad_pillars) {
  constexpr std::string_view kLayer = "scatter_to_bev_backward";
  const nn::Shape canvas = grad_canvas.shape();
  const std::ptrdiff_t c = canvas.c;
  const auto pillars = static_cast<std::ptrdiff_t>(coords.size());
  detail::require_shape(kLayer, "grad_pillars", grad_pillars.shape(),
                        nn::Shape::matrix(pillars, c));
  for (const nn::BevCoord& b : coords) {
    if (b.batch < 0 || b.batch >= canvas.n || b.y < 0 || b.y >= canvas.h || b.x < 0 ||
        b.x >= canvas.w) {
      throw TrainError("scatter_to_bev_backward: coordinate (" + std::to_string(b.batch) + ", " +
                       std::to_string(b.y) + ", " + std::to_string(b.x) + ") outside canvas " +
                       detail::to_string(canvas));
    }
  }
  // Later pillars overwrote earlier ones in the same cell: walk backwards and give each cell's
  // gradient only to the first pillar met.
  std::vector<bool> taken(static_cast<std::size_t>(canvas.rows()), false);
  for (std::ptrdiff_t p = pillars - 1; p >= 0; --p) {
    const nn::BevCoord& b = coords[static_cast<std::size_t>(p)];
    const std::ptrdiff_t cell =
        (static_cast<std::ptrdiff_t>(b.batch) * canvas.h + b.y) * canvas.w + b.x;
    float* dst = grad_pillars.data() + p * c;
    if (taken[static_cast<std::size_t>(cell)]) {
      std::fill(dst, dst + c, 0.0F);
      continue;
    }
    taken[static_cast<std::size_t>(cell)] = true;
    const float* src = grad_canvas.data() + cell * c;
    std::copy(src, src + c, dst);
  }
}

}  // namespace mixsup::train
