#include "mixsup/geometry/footprint.hpp"

#include <cmath>

namespace mixsup::geometry {
namespace {

// Two convex quadrilaterals intersect in at most 8 vertices; clipping a convex n-gon by a
// half-plane yields at most n + 1.
constexpr int kMaxVertices = 16;

struct Polygon {
  double x[kMaxVertices];
  double y[kMaxVertices];
  int n = 0;
};

// Sutherland-Hodgman: keeps the part of `in` on the left of the directed line p -> q.
void clip(const Polygon& in, double px, double py, double qx, double qy, Polygon& out) noexcept {
  out.n = 0;
  if (in.n == 0) {
    return;
  }
  const double ex = qx - px;
  const double ey = qy - py;
  int s = in.n - 1;
  double ds = ex * (in.y[s] - py) - ey * (in.x[s] - px);
  for (int e = 0; e < in.n; ++e) {
    const double de = ex * (in.y[e] - py) - ey * (in.x[e] - px);
    const bool in_s = ds >= 0.0;
    const bool in_e = de >= 0.0;
    if (in_s != in_e && out.n < kMaxVertices) {
      const double t = ds / (ds - de);
      out.x[out.n] = in.x[s] + t * (in.x[e] - in.x[s]);
      out.y[out.n] = in.y[s] + t * (in.y[e] - in.y[s]);
      ++out.n;
    }
    if (in_e && out.n < kMaxVertices) {
      out.x[out.n] = in.x[e];
      out.y[out.n] = in.y[e];
      ++out.n;
    }
    s = e;
    ds = de;
  }
}

double area(const Polygon& p) noexcept {
  double twice = 0.0;
  for (int i = 0, j = p.n - 1; i < p.n; j = i++) {
    twice += p.x[j] * p.y[i] - p.x[i] * p.y[j];
  }
  return 0.5 * std::fabs(twice);
}

}  // namespace

BevFootprint bev_footprint(const Box& box) noexcept {
  BevFootprint f{};
  f.cx = box.x;
  f.cy = box.y;
  const double c = std::cos(static_cast<double>(box.yaw));
  const double s = std::sin(static_cast<double>(box.yaw));
  const double hl = 0.5 * static_cast<double>(box.l);
  const double hw = 0.5 * static_cast<double>(box.w);
  const double lx[4] = {hl, -hl, -hl, hl};
  const double ly[4] = {hw, hw, -hw, -hw};
  for (std::size_t i = 0; i < 4; ++i) {
    f.corners[2 * i] = c * lx[i] - s * ly[i];
    f.corners[2 * i + 1] = s * lx[i] + c * ly[i];
  }
  f.radius = std::hypot(hl, hw);
  f.area = 4.0 * hl * hw;
  return f;
}

double intersection_area(const BevFootprint& a, const BevFootprint& b) noexcept {
  // Work relative to a's centre. The negated test is false for NaN, so bad input ends here.
  const double dx = b.cx - a.cx;
  const double dy = b.cy - a.cy;
  const double reach = a.radius + b.radius;
  if (!(dx * dx + dy * dy < reach * reach) || !(a.area > 0.0) || !(b.area > 0.0)) {
    return 0.0;
  }
  Polygon p;
  Polygon q;
  p.n = 4;
  for (int i = 0; i < 4; ++i) {
    p.x[i] = a.corners[static_cast<std::size_t>(2 * i)];
    p.y[i] = a.corners[static_cast<std::size_t>(2 * i + 1)];
  }
  Polygon* in = &p;
  Polygon* out = &q;
  for (std::size_t i = 0; i < 4; ++i) {
    const std::size_t j = (i + 1) % 4;
    clip(*in, dx + b.corners[2 * i], dy + b.corners[2 * i + 1], dx + b.corners[2 * j],
         dy + b.corners[2 * j + 1], *out);
    Polygon* t = in;
    in = out;
    out = t;
  }
  const double inter = area(*in);
  return std::isfinite(inter) ? inter : 0.0;
}

float iou(const BevFootprint& a, const BevFootprint& b) noexcept {
  const double inter = intersection_area(a, b);
  const double uni = a.area + b.area - inter;
  if (!(inter > 0.0) || !(uni > 0.0)) {
    return 0.0F;
  }
  const double r = inter / uni;
  return static_cast<float>(r < 1.0 ? r : 1.0);
}

}  // namespace mixsup::geometry
