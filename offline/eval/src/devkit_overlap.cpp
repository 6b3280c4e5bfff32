// The devkit's overlap functions in double: imageBoxOverlap, groundBoxOverlap (rotated
// rectangles in the camera's x-z plane) and box3DOverlap (that, times the camera-y overlap).
// Boost.Geometry clips the polygons there; here a convex clip gives the same areas to
// rounding.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

#include "mixsup/eval/devkit.hpp"

namespace mixsup::eval::devkit {
namespace {

struct P {
  double x;
  double z;
};
using Quad = std::array<P, 4>;

// toPolygon: corners (+-l/2, +-w/2) turned by [[cos ry, sin ry], [-sin ry, cos ry]].
Quad corners(const Row& r) noexcept {
  const double c = std::cos(r.ry);
  const double s = std::sin(r.ry);
  const std::array<double, 4> a{r.l / 2, r.l / 2, -r.l / 2, -r.l / 2};
  const std::array<double, 4> b{r.w / 2, -r.w / 2, -r.w / 2, r.w / 2};
  Quad q{};
  for (std::size_t i = 0; i < 4; ++i) {
    q[i] = {c * a[i] + s * b[i] + r.t1, -s * a[i] + c * b[i] + r.t3};
  }
  return q;
}

double cross(const P& o, const P& a, const P& b) noexcept {
  return (a.x - o.x) * (b.z - o.z) - (a.z - o.z) * (b.x - o.x);
}

template <std::size_t N>
double signed_area(const std::array<P, N>& p, std::size_t n) noexcept {
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const P& a = p[i];
    const P& b = p[(i + 1) % n];
    s += a.x * b.z - b.x * a.z;
  }
  return 0.5 * s;
}

// Area of the intersection of two convex quadrilaterals (Sutherland-Hodgman).
double intersection_area(Quad a, Quad b) noexcept {
  if (signed_area(a, 4) < 0.0) {
    std::reverse(a.begin(), a.end());
  }
  if (signed_area(b, 4) < 0.0) {
    std::reverse(b.begin(), b.end());
  }
  constexpr std::size_t kMax = 16;  // a convex 4-gon clipped by 4 half-planes has <= 8 corners
  std::array<P, kMax> poly{};
  std::array<P, kMax> next{};
  std::size_t n = 4;
  std::copy(a.begin(), a.end(), poly.begin());
  for (std::size_t e = 0; e < 4 && n > 0; ++e) {
    const P& c0 = b[e];
    const P& c1 = b[(e + 1) % 4];
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const P& cur = poly[i];
      const P& prev = poly[(i + n - 1) % n];
      const double dc = cross(c0, c1, cur);
      const double dp = cross(c0, c1, prev);
      if (dc >= 0.0) {
        if (dp < 0.0 && m < kMax) {
          const double t = dp / (dp - dc);
          next[m++] = {prev.x + t * (cur.x - prev.x), prev.z + t * (cur.z - prev.z)};
        }
        if (m < kMax) {
          next[m++] = cur;
        }
      } else if (dp >= 0.0 && m < kMax) {
        const double t = dp / (dp - dc);
        next[m++] = {prev.x + t * (cur.x - prev.x), prev.z + t * (cur.z - prev.z)};
      }
    }
    poly = next;
    n = m;
  }
  return n < 3 ? 0.0 : std::fabs(signed_area(poly, n));
}

// Whether the rectangles' circumscribed circles meet: if not, the intersection is empty.
bool may_meet(const Row& a, const Row& b) noexcept {
  const double dx = a.t1 - b.t1;
  const double dz = a.t3 - b.t3;
  const double r = 0.5 * (std::hypot(a.l, a.w) + std::hypot(b.l, b.w));
  return dx * dx + dz * dz <= r * r;
}

double ground_intersection(const Row& d, const Row& g) noexcept {
  return may_meet(d, g) ? intersection_area(corners(d), corners(g)) : 0.0;
}

double ratio(double inter, double det, double gt, int criterion) noexcept {
  if (criterion == -1) {
    return inter / (det + gt - inter);
  }
  return criterion == 0 ? inter / det : inter / gt;
}

}  // namespace

double image_overlap(const Row& a, const Row& b, int criterion) noexcept {
  const double w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
  const double h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
  if (w <= 0 || h <= 0) {
    return 0.0;
  }
  const double a_area = (a.x2 - a.x1) * (a.y2 - a.y1);
  const double b_area = (b.x2 - b.x1) * (b.y2 - b.y1);
  return ratio(w * h, a_area, b_area, criterion);
}

double ground_overlap(const Row& det, const Row& gt, int criterion) noexcept {
  const double inter = ground_intersection(det, gt);
  return ratio(inter, std::fabs(det.l * det.w), std::fabs(gt.l * gt.w), criterion);
}

double box3d_overlap(const Row& det, const Row& gt, int criterion) noexcept {
  const double inter_area = ground_intersection(det, gt);
  const double ymax = std::min(det.t2, gt.t2);
  const double ymin = std::max(det.t2 - det.h, gt.t2 - gt.h);
  const double inter = inter_area * std::max(0.0, ymax - ymin);
  return ratio(inter, det.h * det.l * det.w, gt.h * gt.l * gt.w, criterion);
}

}  // namespace mixsup::eval::devkit
