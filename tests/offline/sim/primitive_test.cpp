#include "mixsup/sim/primitive.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "mixsup/sim/rng.hpp"

namespace mixsup::sim {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

Eigen::Isometry3d at(double x, double y, double z, double yaw = 0.0) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Vector3d(x, y, z);
  return p;
}

constexpr auto kCls = io::PointClass::building;

TEST(PrimitiveTest, BoxFaceAtKnownDistance) {
  const Primitive wall = make_box(at(10.2, 0.0, 0.0), {0.4, 4.0, 3.0}, {}, kCls);
  EXPECT_NEAR(intersect(wall, Vector3f::Zero(), Vector3f::UnitX()), 10.0F, 1e-5F);
  EXPECT_EQ(intersect(wall, Vector3f::Zero(), -Vector3f::UnitX()), kNoHit);
  EXPECT_EQ(intersect(wall, Vector3f::Zero(), Vector3f::UnitX(), 0.0F, 9.0F), kNoHit);
  // A ray passing just above the top misses.
  EXPECT_EQ(intersect(wall, Vector3f::Zero(), Vector3f(1.0F, 0.0F, 0.16F).normalized()), kNoHit);
  const Vector3f n = surface_normal(wall, Vector3f(10.0F, 0.3F, 0.2F));
  EXPECT_NEAR(n.x(), -1.0F, 1e-6F);
  // The same wall turned by 45 degrees about its centre: the near corner edge is at
  // 10.2 - diagonal of the half footprint.
  const Primitive turned =
      make_box(at(10.2, 0.0, 0.0, std::numbers::pi / 4.0), {2.0, 2.0, 3.0}, {}, kCls);
  EXPECT_NEAR(intersect(turned, Vector3f::Zero(), Vector3f::UnitX()), 10.2F - std::sqrt(2.0F),
              1e-5F);
}

TEST(PrimitiveTest, SphereEllipsoidAndCylinder) {
  const Primitive ball = make_ellipsoid(at(5.0, 0.0, 0.0), {1.0, 1.0, 1.0}, {}, kCls);
  EXPECT_NEAR(intersect(ball, Vector3f::Zero(), Vector3f::UnitX()), 4.0F, 1e-5F);
  const Primitive egg = make_ellipsoid(at(0.0, 5.0, 0.0), {0.5, 2.0, 1.0}, {}, kCls);
  EXPECT_NEAR(intersect(egg, Vector3f::Zero(), Vector3f::UnitY()), 3.0F, 1e-5F);
  const Primitive post = make_cylinder(at(0.0, -8.0, 1.0), 0.5, 2.0, {}, kCls);
  EXPECT_NEAR(intersect(post, Vector3f(0.0F, 0.0F, 0.5F), -Vector3f::UnitY()), 7.5F, 1e-5F);
  // From above, straight down onto the top cap at z = 2.
  EXPECT_NEAR(intersect(post, Vector3f(0.1F, -8.0F, 10.0F), -Vector3f::UnitZ()), 8.0F, 1e-5F);
  // A wheel: the cylinder's axis along y; seen side-on along y it is a disc of radius 0.3.
  Eigen::Isometry3d wheel_pose = at(0.0, 6.0, 0.3);
  wheel_pose.linear() =
      Eigen::AngleAxisd(std::numbers::pi / 2.0, Vector3d::UnitX()).toRotationMatrix();
  const Primitive wheel = make_cylinder(wheel_pose, 0.3, 0.2, {}, kCls);
  EXPECT_NEAR(intersect(wheel, Vector3f(0.0F, 0.0F, 0.3F), Vector3f::UnitY()), 5.9F, 1e-5F);
  EXPECT_EQ(intersect(wheel, Vector3f(0.0F, 0.0F, 0.65F), Vector3f::UnitY()), kNoHit);
}

// Random rays against random oriented shapes: a reported hit lies on the surface, and the ray
// before it never enters the shape.
TEST(PrimitiveTest, HitsLieOnTheSurfaceAndNothingIsSkipped) {
  Rng rng(11);
  int hits = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Isometry3d pose = at(rng.uniform(4, 8), rng.uniform(-2, 2), rng.uniform(-1, 1));
    pose.linear() = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal())
                        .normalized()
                        .toRotationMatrix();
    const Vector3d size(rng.uniform(0.2, 2), rng.uniform(0.2, 2), rng.uniform(0.2, 2));
    const auto shape = static_cast<Shape>(trial % 3);
    const Primitive p = shape == Shape::box ? make_box(pose, size, {}, kCls)
                        : shape == Shape::ellipsoid
                            ? make_ellipsoid(pose, size, {}, kCls)
                            : make_cylinder(pose, size.x(), size.z(), {}, kCls);
    const auto inside = [&](const Vector3f& w) {
      const Vector3f u = p.inv * (w - p.c);
      switch (shape) {
        case Shape::box:
          return u.cwiseAbs().maxCoeff() <= 1.0F;
        case Shape::ellipsoid:
          return u.squaredNorm() <= 1.0F;
        case Shape::cylinder:
          return u.x() * u.x() + u.y() * u.y() <= 1.0F && std::abs(u.z()) <= 1.0F;
      }
      return false;
    };
    const Vector3f target = p.c + Vector3f(static_cast<float>(rng.uniform(-1, 1)),
                                           static_cast<float>(rng.uniform(-1, 1)),
                                           static_cast<float>(rng.uniform(-1, 1)));
    const Vector3f d = target.normalized();
    const float t = intersect(p, Vector3f::Zero(), d);
    const float t_end = t == kNoHit ? 20.0F : t;
    for (int s = 1; s < 400; ++s) {
      const float ts = t_end * static_cast<float>(s) / 400.0F * 0.999F;
      ASSERT_FALSE(inside(ts * d)) << "trial " << trial << " entered before the hit";
    }
    if (t != kNoHit) {
      ++hits;
      EXPECT_TRUE(inside((t + 1e-3F) * d) || !inside((t - 1e-3F) * d)) << "trial " << trial;
      EXPECT_TRUE(inside((t + 2e-3F) * d)) << "trial " << trial;
    }
    // The bounds hold every point of the shape that a ray can find.
    if (t != kNoHit) {
      const Vector3f h = t * d;
      EXPECT_TRUE((h.array() >= p.lo.array() - 1e-4F).all() &&
                  (h.array() <= p.hi.array() + 1e-4F).all());
    }
  }
  EXPECT_GT(hits, 100);
}

TEST(PrimitiveTest, TightBoxOfPartsIsExact) {
  // Two boxes side by side in a frame turned by 30 degrees.
  const double yaw = std::numbers::pi / 6.0;
  const Eigen::Isometry3d frame = at(3.0, 4.0, 0.0, yaw);
  const Primitive a = transformed(make_box(at(-1.0, 0.0, 0.5), {2.0, 1.0, 1.0}, {}, kCls), frame);
  const Primitive b = transformed(make_box(at(0.5, 0.0, 0.75), {1.0, 0.8, 1.5}, {}, kCls), frame);
  const Primitive parts[] = {a, b};
  const geometry::Box box = tight_box(parts, yaw);
  EXPECT_NEAR(box.l, 3.0F, 1e-5F);
  EXPECT_NEAR(box.w, 1.0F, 1e-5F);
  EXPECT_NEAR(box.h, 1.5F, 1e-5F);
  EXPECT_NEAR(box.z, 0.75F, 1e-5F);
  // The centre is at local (-0.5, 0): turned into the world.
  EXPECT_NEAR(box.x, 3.0F - 0.5F * std::cos(static_cast<float>(yaw)), 1e-5F);
  EXPECT_NEAR(box.y, 4.0F - 0.5F * std::sin(static_cast<float>(yaw)), 1e-5F);
  EXPECT_NEAR(box.yaw, static_cast<float>(yaw), 1e-6F);
  // An ellipsoid's extent along its long axis is its radius.
  const Primitive e = make_ellipsoid(at(0.0, 0.0, 0.0, yaw), {2.0, 0.5, 0.3}, {}, kCls);
  EXPECT_NEAR(support(e, Vector3d(std::cos(yaw), std::sin(yaw), 0.0)), 2.0, 1e-5);
  EXPECT_NEAR(support(e, Vector3d::UnitZ()), 0.3, 1e-6);
}

TEST(RngTest, UniformAndNormalAreSeededAndSane) {
  Rng a(42);
  Rng b(42);
  double sum = 0.0;
  double sq = 0.0;
  constexpr int kN = 20000;
  for (int i = 0; i < kN; ++i) {
    const double x = a.normal();
    ASSERT_EQ(x, b.normal());
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / kN, 0.0, 0.03);
  EXPECT_NEAR(sq / kN, 1.0, 0.04);
  Rng c(43);
  EXPECT_NE(Rng(42).uniform(), c.uniform());
  for (int i = 0; i < 1000; ++i) {
    const int k = a.uniform_int(2, 5);
    ASSERT_GE(k, 2);
    ASSERT_LE(k, 5);
  }
}

}  // namespace
}  // namespace mixsup::sim
