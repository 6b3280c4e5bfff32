// Background things: street furniture whose size and shape resemble the label classes (the
// "hard in semantics" part of the world), vehicles that are not label classes, and
// vegetation, lights and signs.

#include <cmath>
#include <numbers>

#include "parts.hpp"

namespace mixsup::sim::detail {
namespace {

using Eigen::Vector3d;
constexpr auto kClutter = io::PointClass::clutter;

Material colour(Rng& rng, double lo = 0.1, double hi = 0.7) {
  return {static_cast<float>(rng.uniform(lo, hi)), 0.0F};
}

void add_wheels(Parts& parts, double l, double w, double r, int axles) {
  const Material tire{0.05F, 0.2F};
  for (int a = 0; a < axles; ++a) {
    const double x = axles == 1 ? 0.0 : -l / 2.0 + 0.9 + (l - 1.8) * a / (axles - 1);
    for (const double sy : {-1.0, 1.0}) {
      parts.push_back(make_cylinder(axis_pose({x, sy * (w / 2.0 - 0.14), r}, Vector3d::UnitY()), r,
                                    0.26, tire, kClutter));
    }
  }
}

Parts van(Rng& rng) {
  const double l = rng.uniform(4.6, 5.6);
  const double w = rng.uniform(1.85, 2.05);
  const double h = rng.uniform(1.95, 2.5);
  const double hood = rng.uniform(0.7, 1.1);
  const Material body = colour(rng, 0.2, 0.8);
  Parts parts;
  parts.push_back(
      make_box(pose_at({0.0, 0.0, 0.2 + 0.25 * h}), {l, w, 0.5 * h - 0.4}, body, kClutter));
  parts.push_back(make_box(pose_at({-hood / 2.0, 0.0, 0.75 * h - 0.1}),
                           {l - hood, w, 0.5 * h + 0.2}, body, kClutter));
  add_wheels(parts, l, w, 0.34, 2);
  return parts;
}

Parts truck(Rng& rng) {
  const double cab = rng.uniform(1.8, 2.3);
  const double cargo = rng.uniform(4.5, 7.5);
  const double w = rng.uniform(2.3, 2.5);
  const double h = rng.uniform(3.0, 3.8);
  const double l = cab + cargo + 0.2;
  Parts parts;
  parts.push_back(make_box(pose_at({l / 2.0 - cab / 2.0, 0.0, 0.5 + 0.5 * (h - 0.8)}),
                           {cab, w, h - 0.8}, colour(rng, 0.2, 0.8), kClutter));
  parts.push_back(make_box(pose_at({-l / 2.0 + cargo / 2.0, 0.0, 0.55 + 0.5 * (h - 0.55)}),
                           {cargo, w, h - 0.55}, colour(rng, 0.3, 0.8), kClutter));
  add_wheels(parts, l, w, 0.48, 3);
  return parts;
}

// A box trailer on one axle with its drawbar: a car's footprint, lower and without a cabin.
Parts trailer(Rng& rng) {
  const double l = rng.uniform(2.4, 3.4);
  const double w = rng.uniform(1.45, 1.8);
  const double bed = 0.55;
  const double side = rng.uniform(0.35, 0.9);
  const Material body = colour(rng, 0.2, 0.8);
  Parts parts;
  parts.push_back(make_box(pose_at({0.0, 0.0, bed + side / 2.0}), {l, w, side}, body, kClutter));
  parts.push_back(make_box(pose_at({l / 2.0 + 0.6, 0.0, bed}), {1.2, 0.08, 0.08}, body, kClutter));
  add_wheels(parts, l, w, 0.28, 1);
  return parts;
}

// A builder's skip: a steel bin of a small car's size standing on the road.
Parts skip(Rng& rng) {
  const double l = rng.uniform(3.0, 4.2);
  const double w = rng.uniform(1.6, 1.9);
  const double h = rng.uniform(1.0, 1.5);
  const Material steel = colour(rng, 0.3, 0.8);
  Parts parts;
  parts.push_back(make_box(pose_at({0.0, 0.0, 0.05 + h / 2.0}), {l, w, h}, steel, kClutter));
  for (const double sx : {-1.0, 1.0}) {  // the lifting lugs at its ends
    parts.push_back(make_box(pose_at({sx * (l / 2.0 + 0.05), 0.0, 0.7 * h}), {0.1, 0.9 * w, 0.15},
                             steel, kClutter));
  }
  return parts;
}

}  // namespace

Parts build_clutter(Clutter kind, Rng& rng) {
  Parts parts;
  switch (kind) {
    case Clutter::bin:
      if (rng.bernoulli(0.5)) {  // a wheelie bin
        const double h = rng.uniform(0.95, 1.1);
        parts.push_back(
            make_box(pose_at({0.0, 0.0, h / 2.0}), {0.58, 0.72, h}, colour(rng), kClutter));
        parts.push_back(
            make_box(pose_at({0.03, 0.0, h + 0.02}), {0.64, 0.74, 0.04}, colour(rng), kClutter));
      } else {
        const double h = rng.uniform(0.8, 1.05);
        parts.push_back(make_cylinder(pose_at({0.0, 0.0, h / 2.0}), rng.uniform(0.22, 0.32), h,
                                      colour(rng), kClutter));
      }
      break;
    case Clutter::bollard: {
      const int n = rng.bernoulli(0.5) ? 1 : rng.uniform_int(2, 4);
      const double h = rng.uniform(0.75, 1.1);
      const double r = rng.uniform(0.07, 0.13);
      const Material m = colour(rng, 0.3, 0.8);
      for (int i = 0; i < n; ++i) {
        const double y = (i - 0.5 * (n - 1)) * 1.3;
        parts.push_back(make_cylinder(pose_at({0.0, y, h / 2.0}), r, h, m, kClutter));
        parts.push_back(make_ellipsoid(pose_at({0.0, y, h}), {r, r, 0.6 * r}, m, kClutter));
      }
      break;
    }
    case Clutter::mailbox: {
      const double h = rng.uniform(1.0, 1.3);
      const Material m = colour(rng, 0.15, 0.6);
      parts.push_back(make_box(pose_at({0.0, 0.0, h / 2.0}), {0.45, 0.5, h}, m, kClutter));
      parts.push_back(
          make_cylinder(axis_pose({0.0, 0.0, h}, Vector3d::UnitX()), 0.25, 0.45, m, kClutter));
      break;
    }
    case Clutter::hydrant: {
      const Material m = colour(rng, 0.3, 0.7);
      const double h = rng.uniform(0.5, 0.75);
      parts.push_back(make_cylinder(pose_at({0.0, 0.0, h / 2.0}), 0.12, h, m, kClutter));
      parts.push_back(make_ellipsoid(pose_at({0.0, 0.0, h}), {0.13, 0.13, 0.1}, m, kClutter));
      parts.push_back(make_cylinder(axis_pose({0.0, 0.0, 0.7 * h}, Vector3d::UnitY()), 0.05, 0.36,
                                    m, kClutter));
      break;
    }
    case Clutter::bench: {
      const Material m = colour(rng, 0.15, 0.5);
      const double l = rng.uniform(1.4, 2.0);
      parts.push_back(make_box(pose_at({0.0, 0.0, 0.45}), {0.45, l, 0.05}, m, kClutter));
      parts.push_back(make_box(pose_at({-0.22, 0.0, 0.75}), {0.05, l, 0.4}, m, kClutter));
      for (const double y : {-0.42 * l, 0.42 * l}) {
        parts.push_back(make_box(pose_at({0.0, y, 0.22}), {0.4, 0.05, 0.44}, m, kClutter));
      }
      break;
    }
    case Clutter::ticket_machine: {
      const double h = rng.uniform(1.45, 1.85);  // a pedestrian's height and width
      parts.push_back(make_box(pose_at({0.0, 0.0, h / 2.0}), {0.35, rng.uniform(0.4, 0.6), h},
                               colour(rng, 0.2, 0.6), kClutter));
      break;
    }
    case Clutter::statue: {
      // A figure of a pedestrian's shape and pose on a plinth: only the plinth under it and
      // its one material tell it apart.
      const double plinth = rng.uniform(0.15, 0.7);
      const double side = rng.uniform(0.5, 0.8);
      const Material stone = colour(rng, 0.2, 0.5);
      parts.push_back(
          make_box(pose_at({0.0, 0.0, plinth / 2.0}), {side, side, plinth}, stone, kClutter));
      const Eigen::Isometry3d up = pose_at({0.0, 0.0, plinth});
      for (Primitive p : build_pedestrian(rng)) {
        p.point_class = kClutter;
        p.material = stone;
        parts.push_back(transformed(p, up));
      }
      break;
    }
    case Clutter::bicycles: {
      const int n = rng.bernoulli(0.5) ? 1 : rng.uniform_int(2, 4);
      for (int i = 0; i < n; ++i) {
        // Side by side as at a rack, each facing either way.
        const Eigen::Isometry3d at = pose_at({0.0, (i - 0.5 * (n - 1)) * 0.75, 0.0},
                                             rng.bernoulli(0.5) ? 0.0 : std::numbers::pi);
        for (const Primitive& p :
             build_bicycle(rng, rng.normal_clamped(1.0, 0.06, 0.86, 1.15), kClutter).parts) {
          parts.push_back(transformed(p, at));
        }
      }
      break;
    }
    case Clutter::van:
      return van(rng);
    case Clutter::truck:
      return truck(rng);
    case Clutter::trailer:
      return trailer(rng);
    case Clutter::skip:
      return skip(rng);
  }
  return parts;
}

Parts build_tree(Rng& rng) {
  constexpr auto kVeg = io::PointClass::vegetation;
  const Material bark{0.3F, 0.0F};
  const Material leaves{static_cast<float>(rng.uniform(0.35, 0.55)), 0.35F};
  const double trunk_h = rng.uniform(2.4, 4.2);
  const double rxy = rng.uniform(1.3, 2.8);
  const double rz = rng.uniform(1.2, 2.6);
  Parts parts;
  parts.push_back(make_cylinder(pose_at({0.0, 0.0, trunk_h / 2.0}), rng.uniform(0.12, 0.25),
                                trunk_h, bark, kVeg));
  parts.push_back(
      make_ellipsoid(pose_at({0.0, 0.0, trunk_h + 0.75 * rz}), {rxy, rxy, rz}, leaves, kVeg));
  if (rng.bernoulli(0.3)) {
    const double a = rng.uniform(0.0, 2.0 * std::numbers::pi);
    parts.push_back(make_ellipsoid(
        pose_at({0.6 * rxy * std::cos(a), 0.6 * rxy * std::sin(a), trunk_h + 1.2 * rz}),
        {0.7 * rxy, 0.7 * rxy, 0.7 * rz}, leaves, kVeg));
  }
  return parts;
}

Parts build_bush(Rng& rng) {
  const Vector3d r(rng.uniform(0.4, 1.2), rng.uniform(0.4, 1.2), rng.uniform(0.3, 0.8));
  return {make_ellipsoid(pose_at({0.0, 0.0, 0.8 * r.z()}, rng.uniform(0.0, std::numbers::pi)), r,
                         {static_cast<float>(rng.uniform(0.3, 0.5)), 0.25F},
                         io::PointClass::vegetation)};
}

Parts build_street_light(Rng& rng, double arm_yaw) {
  constexpr auto kPole = io::PointClass::pole;
  const Material metal{0.5F, 0.0F};
  const double h = rng.uniform(6.5, 9.0);
  const double arm = rng.uniform(1.2, 2.5);
  const Vector3d top(0.0, 0.0, h);
  const Vector3d end = top + arm * Vector3d(std::cos(arm_yaw), std::sin(arm_yaw), 0.0);
  Parts parts;
  parts.push_back(
      make_cylinder(pose_at({0.0, 0.0, h / 2.0}), rng.uniform(0.08, 0.13), h, metal, kPole));
  parts.push_back(rod(top, end, 0.08, metal, kPole));
  parts.push_back(make_box(pose_at(end - Vector3d(0.0, 0.0, 0.1), arm_yaw), {0.55, 0.25, 0.15},
                           {0.6F, 0.0F}, kPole));
  return parts;
}

Parts build_sign(Rng& rng, double face_yaw) {
  constexpr auto kPole = io::PointClass::pole;
  const double h = rng.uniform(2.0, 2.7);
  const double size = rng.uniform(0.5, 0.8);
  return {make_cylinder(pose_at({0.0, 0.0, h / 2.0}), 0.035, h, {0.5F, 0.0F}, kPole),
          make_box(pose_at({0.04 * std::cos(face_yaw), 0.04 * std::sin(face_yaw), h + 0.35 * size},
                           face_yaw),
                   {0.03, size, size}, {0.9F, 0.0F}, kPole)};
}

}  // namespace mixsup::sim::detail
