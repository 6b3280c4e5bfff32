#include "mixsup/nn/pillars.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include <Eigen/Core>

#include "detail.hpp"

namespace mixsup::nn {

LayerPlan plan_pillar_max(Shape point_features, std::ptrdiff_t pillars) noexcept {
  if (!point_features.valid() || point_features.c <= 0 || pillars < 0) {
    return {Status::invalid_argument, {}, 0};
  }
  return {Status::ok, Shape::matrix(pillars, point_features.c), 0};
}

Status pillar_max(ConstTensor point_features, std::span<const std::int32_t> pillar_of_point,
                  Tensor output, std::span<std::int32_t> argmax) noexcept {
  const std::ptrdiff_t pillars = output.rows();
  const LayerPlan plan = plan_pillar_max(point_features.shape(), pillars);
  if (plan.status != Status::ok) {
    return plan.status;
  }
  const std::ptrdiff_t c = point_features.c();
  const std::ptrdiff_t points = point_features.rows();
  if (output.c() != c || pillar_of_point.size() != static_cast<std::size_t>(points) ||
      (!argmax.empty() && argmax.size() != output.size())) {
    return Status::shape_mismatch;
  }
  if (detail::overlaps(point_features.span(), output.span())) {
    return Status::invalid_argument;
  }
  for (const std::int32_t p : pillar_of_point) {
    if (p < -1 || p >= pillars) {
      return Status::index_out_of_range;
    }
  }
  constexpr float kLow = -std::numeric_limits<float>::infinity();
  std::fill(output.data(), output.data() + output.size(), kLow);
  if (argmax.empty()) {
    for (std::ptrdiff_t i = 0; i < points; ++i) {
      const std::int32_t p = pillar_of_point[static_cast<std::size_t>(i)];
      if (p < 0) {
        continue;
      }
      detail::ArrayMap o(output.data() + p * c, c);
      o = o.max(detail::ConstArrayMap(point_features.data() + i * c, c));
    }
  } else {
    std::fill(argmax.begin(), argmax.end(), -1);
    for (std::ptrdiff_t i = 0; i < points; ++i) {
      const std::int32_t p = pillar_of_point[static_cast<std::size_t>(i)];
      if (p < 0) {
        continue;
      }
      const float* f = point_features.data() + i * c;
      float* o = output.data() + p * c;
      std::int32_t* a = argmax.data() + p * c;
      for (std::ptrdiff_t j = 0; j < c; ++j) {
        if (f[j] > o[j]) {
          o[j] = f[j];
          a[j] = static_cast<std::int32_t>(i);
        }
      }
    }
  }
  float* o = output.data();
  for (std::size_t j = 0; j < output.size(); ++j) {
    if (o[j] == kLow) {
      o[j] = 0.0F;
    }
  }
  return Status::ok;
}

LayerPlan plan_scatter_to_bev(Shape pillar_features, std::ptrdiff_t batch, std::ptrdiff_t height,
                              std::ptrdiff_t width) noexcept {
  if (!pillar_features.valid() || pillar_features.c <= 0 || batch <= 0 || height <= 0 ||
      width <= 0) {
    return {Status::invalid_argument, {}, 0};
  }
  return {Status::ok, {batch, height, width, pillar_features.c}, 0};
}

Status scatter_to_bev(ConstTensor pillar_features, std::span<const BevCoord> coords,
                      Tensor canvas) noexcept {
  const LayerPlan plan =
      plan_scatter_to_bev(pillar_features.shape(), canvas.n(), canvas.h(), canvas.w());
  if (plan.status != Status::ok) {
    return plan.status;
  }
  const std::ptrdiff_t c = pillar_features.c();
  if (canvas.shape() != plan.output ||
      coords.size() != static_cast<std::size_t>(pillar_features.rows())) {
    return Status::shape_mismatch;
  }
  if (detail::overlaps(pillar_features.span(), canvas.span())) {
    return Status::invalid_argument;
  }
  for (const BevCoord& q : coords) {
    if (q.batch < 0 || q.batch >= canvas.n() || q.y < 0 || q.y >= canvas.h() || q.x < 0 ||
        q.x >= canvas.w()) {
      return Status::index_out_of_range;
    }
  }
  std::fill(canvas.data(), canvas.data() + canvas.size(), 0.0F);
  for (std::size_t p = 0; p < coords.size(); ++p) {
    const BevCoord& q = coords[p];
    const std::ptrdiff_t cell = (q.batch * canvas.h() + q.y) * canvas.w() + q.x;
    std::memcpy(canvas.data() + cell * c,
                pillar_features.data() + static_cast<std::ptrdiff_t>(p) * c,
                static_cast<std::size_t>(c) * sizeof(float));
  }
  return Status::ok;
}

}  // namespace mixsup::nn
