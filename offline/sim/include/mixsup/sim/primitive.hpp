#pragma once
// The shapes the synthetic world is made of. Each primitive is a unit shape (the cube
// [-1, 1]^3, the unit sphere, or the unit cylinder x^2 + y^2 <= 1, |z| <= 1) under an affine map
// world = A u + c. One representation covers oriented boxes, ellipsoids and cylinders in any
// orientation (a swinging arm, a bicycle wheel), and a ray meets it exactly: the ray mapped into
// unit space keeps its parameter t, so the nearest hit there is the nearest hit in the world.

#include <cstdint>
#include <limits>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mixsup/geometry/box.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::sim {

enum class Shape : std::uint8_t { box, ellipsoid, cylinder };

struct Material {
  float reflectivity = 0.3F;  // 0..1: intensity at normal incidence
  float dropout = 0.0F;       // extra probability that a return is lost (glass, black paint)
};

struct Primitive {
  Shape shape = Shape::box;
  io::PointClass point_class = io::PointClass::unknown;
  std::int32_t instance = -1;  // label object id, -1 for background
  Material material{};
  Eigen::Matrix3f a = Eigen::Matrix3f::Identity();    // unit space -> world (linear part)
  Eigen::Matrix3f inv = Eigen::Matrix3f::Identity();  // a^-1
  Eigen::Vector3f c = Eigen::Vector3f::Zero();        // world position of the unit shape's centre
  Eigen::Vector3f lo = Eigen::Vector3f::Zero();       // world axis-aligned bounds
  Eigen::Vector3f hi = Eigen::Vector3f::Zero();
};

// pose places the shape's centre and axes; the sizes are full extents (box), radii (ellipsoid),
// or radius and full height along the local z axis (cylinder).
[[nodiscard]] Primitive make_box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size,
                                 Material material, io::PointClass cls, std::int32_t instance = -1);
[[nodiscard]] Primitive make_ellipsoid(const Eigen::Isometry3d& pose, const Eigen::Vector3d& radii,
                                       Material material, io::PointClass cls,
                                       std::int32_t instance = -1);
[[nodiscard]] Primitive make_cylinder(const Eigen::Isometry3d& pose, double radius, double height,
                                      Material material, io::PointClass cls,
                                      std::int32_t instance = -1);

// The same primitive after a rigid motion (placing a part built in an object's own frame).
[[nodiscard]] Primitive transformed(const Primitive& p, const Eigen::Isometry3d& motion);
// The same primitive under any invertible affine map (a sheared box: a raked windscreen).
[[nodiscard]] Primitive transformed(const Primitive& p, const Eigen::Affine3d& map);

inline constexpr float kNoHit = std::numeric_limits<float>::infinity();

// Nearest t in (t_min, t_max) with origin + t * dir on the primitive's surface, or kNoHit.
// origin_unit = inv * (origin - c) may be computed once per origin (the sensor does).
[[nodiscard]] float intersect_unit(const Primitive& p, const Eigen::Vector3f& origin_unit,
                                   const Eigen::Vector3f& dir, float t_min, float t_max) noexcept;
[[nodiscard]] float intersect(const Primitive& p, const Eigen::Vector3f& origin,
                              const Eigen::Vector3f& dir, float t_min = 0.0F,
                              float t_max = kNoHit) noexcept;

// Outward unit surface normal (world frame) at a world point on or near the surface.
[[nodiscard]] Eigen::Vector3f surface_normal(const Primitive& p,
                                             const Eigen::Vector3f& point) noexcept;

// max over the shape of dir . x (the support function): exact extents along any axis.
[[nodiscard]] double support(const Primitive& p, const Eigen::Vector3d& dir) noexcept;

// The tightest box with heading yaw that holds all the primitives: its geometric centre, l along
// yaw, w across, h along z. The primitives must not be empty.
[[nodiscard]] geometry::Box tight_box(std::span<const Primitive> parts, double yaw) noexcept;

}  // namespace mixsup::sim
