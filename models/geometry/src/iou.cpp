#include "mixsup/geometry/iou.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mixsup/geometry/footprint.hpp"

namespace mixsup::geometry {
namespace {

double height_overlap(const Box& a, const Box& b) noexcept {
  const double top =
      std::min(static_cast<double>(a.z) + 0.5 * a.h, static_cast<double>(b.z) + 0.5 * b.h);
  const double bottom =
      std::max(static_cast<double>(a.z) - 0.5 * a.h, static_cast<double>(b.z) - 0.5 * b.h);
  return top > bottom ? top - bottom : 0.0;
}

float ratio(double inter, double uni) noexcept {
  if (!(inter > 0.0) || !(uni > 0.0)) {
    return 0.0F;
  }
  const double r = inter / uni;
  return static_cast<float>(r < 1.0 ? r : 1.0);
}

struct Rect {
  float x0;
  float y0;
  float x1;
  float y1;
};

// OpenPCDet's boxes3d_nearest_bev_iou: wrap yaw to [-pi/2, pi/2); within 45 degrees of the
// x axis the box keeps (l, w), otherwise it turns into (w, l).
Rect nearest_rect(const Box& b) noexcept {
  const double yaw = b.yaw;
  const double wrapped = yaw - std::floor(yaw / std::numbers::pi + 0.5) * std::numbers::pi;
  const bool along_x = std::fabs(wrapped) < 0.25 * std::numbers::pi;
  const float dx = 0.5F * (along_x ? b.l : b.w);
  const float dy = 0.5F * (along_x ? b.w : b.l);
  return {b.x - dx, b.y - dy, b.x + dx, b.y + dy};
}

float rect_iou(const Rect& a, const Rect& b) noexcept {
  const double iw = std::min(a.x1, b.x1) - std::max(a.x0, b.x0);
  const double ih = std::min(a.y1, b.y1) - std::max(a.y0, b.y0);
  if (!(iw > 0.0) || !(ih > 0.0)) {
    return 0.0F;
  }
  const double inter = iw * ih;
  const double area_a = static_cast<double>(a.x1 - a.x0) * (a.y1 - a.y0);
  const double area_b = static_cast<double>(b.x1 - b.x0) * (b.y1 - b.y0);
  return ratio(inter, area_a + area_b - inter);
}

template <typename PairFn>
Status fill_matrix(std::span<const Box> a, std::span<const Box> b, std::span<float> out,
                   PairFn pair) noexcept {
  if (out.size() < a.size() * b.size()) {
    return Status::output_too_small;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) {
      out[i * b.size() + j] = pair(a[i], b[j]);
    }
  }
  return Status::ok;
}

}  // namespace

double bev_intersection_area(const Box& a, const Box& b) noexcept {
  return intersection_area(bev_footprint(a), bev_footprint(b));
}

float iou_bev(const Box& a, const Box& b) noexcept {
  return iou(bev_footprint(a), bev_footprint(b));
}

float iou_3d(const Box& a, const Box& b) noexcept {
  const double inter = bev_intersection_area(a, b) * height_overlap(a, b);
  const double va = static_cast<double>(a.l) * a.w * a.h;
  const double vb = static_cast<double>(b.l) * b.w * b.h;
  return ratio(inter, va + vb - inter);
}

float iou_bev_nearest(const Box& a, const Box& b) noexcept {
  return rect_iou(nearest_rect(a), nearest_rect(b));
}

Status iou_bev_matrix(std::span<const Box> a, std::span<const Box> b,
                      std::span<float> out) noexcept {
  if (out.size() < a.size() * b.size()) {
    return Status::output_too_small;
  }
  // Most pairs of a scene are far apart: reject them on centre distance before paying for the
  // trigonometry of b's footprint.
  for (std::size_t i = 0; i < a.size(); ++i) {
    const BevFootprint fa = bev_footprint(a[i]);
    for (std::size_t j = 0; j < b.size(); ++j) {
      const double dx = static_cast<double>(b[j].x) - fa.cx;
      const double dy = static_cast<double>(b[j].y) - fa.cy;
      const double reach = fa.radius + 0.5 * std::hypot(static_cast<double>(b[j].l), b[j].w);
      out[i * b.size() + j] =
          dx * dx + dy * dy < reach * reach ? iou(fa, bev_footprint(b[j])) : 0.0F;
    }
  }
  return Status::ok;
}

Status iou_3d_matrix(std::span<const Box> a, std::span<const Box> b,
                     std::span<float> out) noexcept {
  return fill_matrix(a, b, out, [](const Box& p, const Box& q) { return iou_3d(p, q); });
}

Status iou_bev_nearest_matrix(std::span<const Box> a, std::span<const Box> b,
                              std::span<float> out) noexcept {
  return fill_matrix(a, b, out, [](const Box& p, const Box& q) { return iou_bev_nearest(p, q); });
}

}  // namespace mixsup::geometry
