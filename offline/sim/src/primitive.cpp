#include "mixsup/sim/primitive.hpp"

#include <algorithm>
#include <cmath>

namespace mixsup::sim {
namespace {

Primitive make(Shape shape, const Eigen::Isometry3d& pose, const Eigen::Vector3d& scale,
               Material material, io::PointClass cls, std::int32_t instance) {
  Primitive p;
  p.shape = shape;
  p.point_class = cls;
  p.instance = instance;
  p.material = material;
  const Eigen::Matrix3d a = pose.linear() * scale.asDiagonal();
  p.a = a.cast<float>();
  p.inv = a.inverse().cast<float>();
  p.c = pose.translation().cast<float>();
  for (int k = 0; k < 3; ++k) {
    const double h = support(p, Eigen::Vector3d::Unit(k));
    p.lo[k] = static_cast<float>(pose.translation()[k] - h);
    p.hi[k] = static_cast<float>(pose.translation()[k] + h);
  }
  return p;
}

// Nearest root of a t^2 + 2 b t + c = 0 in (t_min, t_max).
float nearest_root(float a, float b, float c, float t_min, float t_max) noexcept {
  const float disc = b * b - a * c;
  if (disc < 0.0F || a <= 0.0F) {
    return kNoHit;
  }
  const float s = std::sqrt(disc);
  const float t0 = (-b - s) / a;
  if (t0 > t_min && t0 < t_max) {
    return t0;
  }
  const float t1 = (-b + s) / a;
  if (t1 > t_min && t1 < t_max) {
    return t1;
  }
  return kNoHit;
}

float hit_box(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
              float t_max) noexcept {
  float t_near = -kNoHit;
  float t_far = kNoHit;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0F) {
      if (o[k] < -1.0F || o[k] > 1.0F) {
        return kNoHit;
      }
      continue;
    }
    const float inv = 1.0F / d[k];
    float t0 = (-1.0F - o[k]) * inv;
    float t1 = (1.0F - o[k]) * inv;
    if (t0 > t1) {
      std::swap(t0, t1);
    }
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far) {
    return kNoHit;
  }
  if (t_near > t_min && t_near < t_max) {
    return t_near;
  }
  // The origin is inside the box: the exit face is the surface seen.
  if (t_far > t_min && t_far < t_max) {
    return t_far;
  }
  return kNoHit;
}

float hit_cylinder(const Eigen::Vector3f& o, const Eigen::Vector3f& d, float t_min,
                   float t_max) noexcept {
  float best = kNoHit;
  // Side: x^2 + y^2 = 1 with |z| <= 1.
  const float a = d.x() * d.x() + d.y() * d.y();
  if (a > 0.0F) {
    const float b = o.x() * d.x() + o.y() * d.y();
    const float c = o.x() * o.x() + o.y() * o.y() - 1.0F;
    const float disc = b * b - a * c;
    if (disc >= 0.0F) {
      const float s = std::sqrt(disc);
      for (const float t : {(-b - s) / a, (-b + s) / a}) {
        if (t > t_min && t < best && t < t_max && std::abs(o.z() + t * d.z()) <= 1.0F) {
          best = t;
          break;
        }
      }
    }
  }
  // Caps: z = +-1 with x^2 + y^2 <= 1.
  if (d.z() != 0.0F) {
    for (const float zc : {-1.0F, 1.0F}) {
      const float t = (zc - o.z()) / d.z();
      if (t > t_min && t < best && t < t_max) {
        const float x = o.x() + t * d.x();
        const float y = o.y() + t * d.y();
        if (x * x + y * y <= 1.0F) {
          best = t;
        }
      }
    }
  }
  return best;
}

}  // namespace

Primitive make_box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, Material material,
                   io::PointClass cls, std::int32_t instance) {
  return make(Shape::box, pose, 0.5 * size, material, cls, instance);
}

Primitive make_ellipsoid(const Eigen::Isometry3d& pose, const Eigen::Vector3d& radii,
                         Material material, io::PointClass cls, std::int32_t instance) {
  return make(Shape::ellipsoid, pose, radii, material, cls, instance);
}

Primitive make_cylinder(const Eigen::Isometry3d& pose, double radius, double height,
                        Material material, io::PointClass cls, std::int32_t instance) {
  return make(Shape::cylinder, pose, Eigen::Vector3d(radius, radius, 0.5 * height), material, cls,
              instance);
}

Primitive transformed(const Primitive& p, const Eigen::Affine3d& map) {
  const Eigen::Matrix3d a = map.linear() * p.a.cast<double>();
  const Eigen::Vector3d c = map * p.c.cast<double>();
  Primitive q = p;
  q.a = a.cast<float>();
  q.inv = a.inverse().cast<float>();
  q.c = c.cast<float>();
  for (int k = 0; k < 3; ++k) {
    const double h = support(q, Eigen::Vector3d::Unit(k));
    q.lo[k] = static_cast<float>(c[k] - h);
    q.hi[k] = static_cast<float>(c[k] + h);
  }
  return q;
}

Primitive transformed(const Primitive& p, const Eigen::Isometry3d& motion) {
  return transformed(p, Eigen::Affine3d(motion.matrix()));
}

float intersect_unit(const Primitive& p, const Eigen::Vector3f& origin_unit,
                     const Eigen::Vector3f& dir, float t_min, float t_max) noexcept {
  const Eigen::Vector3f d = p.inv * dir;
  switch (p.shape) {
    case Shape::box:
      return hit_box(origin_unit, d, t_min, t_max);
    case Shape::ellipsoid:
      return nearest_root(d.squaredNorm(), origin_unit.dot(d), origin_unit.squaredNorm() - 1.0F,
                          t_min, t_max);
    case Shape::cylinder:
      return hit_cylinder(origin_unit, d, t_min, t_max);
  }
  return kNoHit;
}

float intersect(const Primitive& p, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir,
                float t_min, float t_max) noexcept {
  return intersect_unit(p, p.inv * (origin - p.c), dir, t_min, t_max);
}

Eigen::Vector3f surface_normal(const Primitive& p, const Eigen::Vector3f& point) noexcept {
  const Eigen::Vector3f u = p.inv * (point - p.c);
  Eigen::Vector3f n = Eigen::Vector3f::Zero();
  switch (p.shape) {
    case Shape::box: {
      int k = 0;
      u.cwiseAbs().maxCoeff(&k);
      n[k] = u[k] < 0.0F ? -1.0F : 1.0F;
      break;
    }
    case Shape::ellipsoid:
      n = u;
      break;
    case Shape::cylinder: {
      const float radial = std::sqrt(u.x() * u.x() + u.y() * u.y());
      if (std::abs(u.z()) > radial) {
        n.z() = u.z() < 0.0F ? -1.0F : 1.0F;
      } else {
        n.x() = u.x();
        n.y() = u.y();
      }
      break;
    }
  }
  // Normals map with the inverse transpose.
  Eigen::Vector3f w = p.inv.transpose() * n;
  const float len = w.norm();
  return len > 0.0F ? Eigen::Vector3f(w / len) : Eigen::Vector3f::UnitZ();
}

double support(const Primitive& p, const Eigen::Vector3d& dir) noexcept {
  const Eigen::Vector3d v = p.a.cast<double>().transpose() * dir;  // the direction in unit space
  switch (p.shape) {
    case Shape::box:
      return v.cwiseAbs().sum();
    case Shape::ellipsoid:
      return v.norm();
    case Shape::cylinder:
      return std::hypot(v.x(), v.y()) + std::abs(v.z());
  }
  return 0.0;
}

geometry::Box tight_box(std::span<const Primitive> parts, double yaw) noexcept {
  const Eigen::Vector3d ex(std::cos(yaw), std::sin(yaw), 0.0);
  const Eigen::Vector3d ey(-std::sin(yaw), std::cos(yaw), 0.0);
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d axes[3] = {ex, ey, ez};
  double lo[3] = {kNoHit, kNoHit, kNoHit};
  double hi[3] = {-kNoHit, -kNoHit, -kNoHit};
  for (const Primitive& p : parts) {
    const Eigen::Vector3d c = p.c.cast<double>();
    for (int k = 0; k < 3; ++k) {
      const double m = axes[k].dot(c);
      const double h = support(p, axes[k]);
      lo[k] = std::min(lo[k], m - h);
      hi[k] = std::max(hi[k], m + h);
    }
  }
  const Eigen::Vector3d centre =
      0.5 * ((lo[0] + hi[0]) * ex + (lo[1] + hi[1]) * ey + (lo[2] + hi[2]) * ez);
  return {static_cast<float>(centre.x()),
          static_cast<float>(centre.y()),
          static_cast<float>(centre.z()),
          static_cast<float>(hi[0] - lo[0]),
          static_cast<float>(hi[1] - lo[1]),
          static_cast<float>(hi[2] - lo[2]),
          geometry::normalize_yaw(static_cast<float>(yaw))};
}

}  // namespace mixsup::sim
