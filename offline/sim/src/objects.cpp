// The three label classes, each from several primitives so that at LiDAR resolution they have
// the silhouettes a detector must learn: a car's body, cabin and wheels; a pedestrian's legs,
// torso, arms and head in a walking or standing pose; a rider on a bicycle.

#include <algorithm>
#include <cmath>
#include <numbers>

#include "parts.hpp"

namespace mixsup::sim::detail {
namespace {

using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

Material paint(Rng& rng) {
  return {static_cast<float>(rng.uniform(0.1, 0.7)), 0.0F};
}

// A wheel: a disc whose axis runs across the vehicle (y).
Primitive wheel(const Vector3d& hub, double radius, double width, Material m, io::PointClass cls) {
  return make_cylinder(axis_pose(hub, Vector3d::UnitY()), radius, width, m, cls);
}

// The knee (or elbow) of a two-segment limb from a to b, bending towards `bend`.
Vector3d joint(const Vector3d& a, const Vector3d& b, double l1, double l2, const Vector3d& bend) {
  const Vector3d ab = b - a;
  const double d = std::clamp(ab.norm(), std::abs(l1 - l2) + 1e-3, l1 + l2 - 1e-3);
  const Vector3d u = ab.normalized();
  const double along = (l1 * l1 - l2 * l2 + d * d) / (2.0 * d);
  const double out = std::sqrt(std::max(0.0, l1 * l1 - along * along));
  Vector3d perp = bend - bend.dot(u) * u;
  perp = perp.norm() > 1e-9 ? Vector3d(perp.normalized()) : Vector3d::UnitX();
  return a + along * u + out * perp;
}

void shift_to_ground(Parts& parts) {
  double lowest = 1e9;
  for (const Primitive& p : parts) {
    lowest = std::min(lowest, static_cast<double>(p.c.z()) - support(p, Vector3d::UnitZ()));
  }
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();
  down.translation() = Vector3d(0.0, 0.0, -lowest);
  for (Primitive& p : parts) {
    p = transformed(p, down);
  }
}

}  // namespace

Eigen::Isometry3d axis_pose(const Vector3d& centre, const Vector3d& axis) {
  // An orthonormal frame with z along the axis, built by hand: Eigen's FromTwoVectors pulls in
  // an SVD for the antiparallel case that GCC 12 warns about under -march=native.
  const Vector3d z = axis.normalized();
  const Vector3d ref = std::abs(z.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  const Vector3d x = ref.cross(z).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = z.cross(x);
  pose.linear().col(2) = z;
  pose.translation() = centre;
  return pose;
}

Eigen::Isometry3d pose_at(const Vector3d& t, double yaw) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = t;
  return pose;
}

Primitive limb(const Vector3d& a, const Vector3d& b, double radius, Material m,
               io::PointClass cls) {
  const Vector3d ab = b - a;
  return make_ellipsoid(axis_pose(0.5 * (a + b), ab), Vector3d(radius, radius, 0.5 * ab.norm()), m,
                        cls);
}

Primitive rod(const Vector3d& a, const Vector3d& b, double thickness, Material m,
              io::PointClass cls) {
  const Vector3d ab = b - a;
  return make_box(axis_pose(0.5 * (a + b), ab), Vector3d(thickness, thickness, ab.norm()), m, cls);
}

namespace {

struct CarShape {
  double l, w, h, clearance, belt, roof, cabin_l, cabin_w, wheel_r, axle;
};

// Front and back differ the way they do on a street: a long, lower bonnet ahead of a cabin set
// back, a raked windscreen (the cabin is a box sheared rearwards with height), a higher boot
// deck, retro-reflective tail lights and weaker headlights. Seen from either end, or in a side
// profile, the car is no longer its own mirror image, so its heading's sign can be learnt.
void build_car_front(Rng& rng, const CarShape& s, CarStyle style, Material body, Parts& parts) {
  constexpr auto kCls = io::PointClass::car;
  const Material glass{0.08F, 0.4F};
  const Material tire{0.05F, 0.2F};
  const Material plate{0.9F, 0.0F};
  const Material tail_light{0.85F, 0.0F};
  const Material head_light{0.3F, 0.0F};
  const bool long_cabin = style == CarStyle::estate || style == CarStyle::suv;
  const double cabin_l = long_cabin ? s.cabin_l : s.l * rng.uniform(0.4, 0.5);
  // Where the windscreen meets the bonnet, measured from the nose: 32-40 % of the length.
  const double screen_base = s.l / 2.0 - s.l * rng.uniform(0.32, 0.4);
  const double bonnet_drop = rng.uniform(0.05, 0.12);  // the bonnet sits below the boot deck
  const double rake = rng.uniform(0.7, 1.1);           // windscreen run per unit of rise
  const double cabin_h = s.h - s.roof - s.belt;

  // Boot and cabin floor at belt height from the tail to the windscreen's base; the bonnet ahead.
  const double rear_len = screen_base + s.l / 2.0;
  parts.push_back(
      make_box(pose_at({screen_base - 0.5 * rear_len, 0.0, 0.5 * (s.clearance + s.belt)}),
               {rear_len, s.w, s.belt - s.clearance}, body, kCls));
  const double bonnet_len = s.l / 2.0 - screen_base;
  const double bonnet_top = s.belt - bonnet_drop;
  parts.push_back(
      make_box(pose_at({screen_base + 0.5 * bonnet_len, 0.0, 0.5 * (s.clearance + bonnet_top)}),
               {bonnet_len, s.w, bonnet_top - s.clearance}, body, kCls));
  if (style == CarStyle::open_top) {
    const Material seat{0.15F, 0.0F};
    parts.push_back(make_box(pose_at({screen_base - 0.1, 0.0, 0.5 * (s.belt + s.h)}),
                             {0.06, s.cabin_w, s.h - s.belt}, glass, kCls));
    for (const double sy : {-0.25, 0.25}) {
      const Vector3d back(screen_base - 0.85, sy * s.w, s.belt + 0.12);
      parts.push_back(make_box(pose_at(back), {0.12, 0.45, 0.5}, seat, kCls));
      if (sy < 0.0 || rng.bernoulli(0.5)) {
        parts.push_back(make_ellipsoid(pose_at(back + Vector3d(0.15, 0.0, 0.4)),
                                       Vector3d(0.1, 0.09, 0.12), {0.35F, 0.0F}, kCls));
      }
    }
  } else {
    // The cabin's front edge at the belt is the windscreen's base; shearing x by -rake per
    // metre of height leans its front (and back) rearwards. Its back edge at the roof stays on
    // the car (long cabins are shortened to fit).
    const double mid_z = s.belt + 0.5 * cabin_h;
    const double lean = rake * 0.5 * cabin_h;
    const double len = std::min(cabin_l, screen_base + s.l / 2.0 - 0.05 - 2.0 * lean);
    const double cabin_x = screen_base - 0.5 * len - lean;  // before the shear
    Eigen::Affine3d shear = Eigen::Affine3d::Identity();
    shear.linear()(0, 2) = -rake;
    shear.translation() = Vector3d(rake * mid_z, 0.0, 0.0);
    parts.push_back(transformed(
        make_box(pose_at({cabin_x, 0.0, mid_z}), {len, s.cabin_w, cabin_h}, glass, kCls), shear));
    parts.push_back(make_box(pose_at({cabin_x - lean, 0.0, s.h - 0.5 * s.roof}),
                             {len, s.cabin_w, s.roof}, body, kCls));
  }
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      parts.push_back(
          wheel({sx * s.axle, sy * (s.w / 2.0 - 0.11), s.wheel_r}, s.wheel_r, 0.2, tire, kCls));
      // Lights at the corners: red reflectors at the tail, clear glass at the nose.
      const double light_z = sx < 0.0 ? s.belt - 0.12 : bonnet_top - 0.1;
      parts.push_back(
          make_box(pose_at({sx * (s.l / 2.0 - 0.015), sy * (s.w / 2.0 - 0.22), light_z}),
                   {0.03, 0.3, 0.12}, sx < 0.0 ? tail_light : head_light, kCls));
    }
    parts.push_back(make_box(pose_at({sx * (s.l / 2.0 - 0.01), 0.0, sx < 0.0 ? 0.6 : 0.4}),
                             {0.02, 0.5, 0.12}, plate, kCls));
  }
}

}  // namespace

Parts build_car(Rng& rng, double variety, bool front) {
  constexpr auto kCls = io::PointClass::car;
  // Drawn first and only when asked for, so that a world without variety is unchanged.
  const CarStyle style = variety > 0.0 && rng.bernoulli(variety)
                             ? static_cast<CarStyle>(rng.uniform_int(1, 3))
                             : CarStyle::saloon;
  // KITTI Car statistics (mean, sd): l 3.88 / 0.43, w 1.63 / 0.10, h 1.53 / 0.14.
  const double l = rng.normal_clamped(3.9, 0.40, 3.2, 5.0);
  const double w = rng.normal_clamped(1.62, 0.10, 1.4, 1.9);
  const double h = rng.normal_clamped(1.54, 0.13, 1.3, 1.95);
  const Material body = paint(rng);
  const Material glass{0.08F, 0.4F};
  const Material tire{0.05F, 0.2F};
  const Material plate{0.9F, 0.0F};
  double clearance = rng.uniform(0.15, 0.24);
  double belt = h * rng.uniform(0.52, 0.62);  // top of the body, bottom of the windows
  const double roof = 0.05;
  double cabin_l = l * rng.uniform(0.42, 0.58);
  const double cabin_w = w * rng.uniform(0.82, 0.9);
  double cabin_x = l * rng.uniform(-0.14, 0.04);  // cabins sit rearwards of centre
  const double r = rng.uniform(0.29, 0.34);
  const double axle = l / 2.0 - rng.uniform(0.65, 0.9);
  if (style == CarStyle::estate || style == CarStyle::suv) {
    // The cabin runs to the tail: a hatchback, an estate or an SUV; an SUV sits higher.
    if (style == CarStyle::suv) {
      clearance = rng.uniform(0.24, 0.32);
      belt = h * rng.uniform(0.58, 0.66);
    }
    cabin_l = l * rng.uniform(0.58, 0.7);
    cabin_x = -0.5 * (l - cabin_l) + l * rng.uniform(0.02, 0.05);
  }

  Parts parts;
  if (front) {
    // A car with a front (README "Cars with a front"): drawn after everything above, so the
    // symmetric car of the older worlds keeps its draws.
    build_car_front(rng, {l, w, h, clearance, belt, roof, cabin_l, cabin_w, r, axle}, style, body,
                    parts);
    return parts;
  }
  parts.push_back(make_box(pose_at({0.0, 0.0, 0.5 * (clearance + belt)}), {l, w, belt - clearance},
                           body, kCls));
  if (style == CarStyle::open_top) {
    // A convertible with its roof down: a windscreen, and the seats and occupants' heads that
    // rays reach through the open top.
    const double screen_x = cabin_x + 0.5 * cabin_l;
    parts.push_back(make_box(pose_at({screen_x, 0.0, 0.5 * (belt + h)}), {0.06, cabin_w, h - belt},
                             glass, kCls));
    const Material seat{0.15F, 0.0F};
    for (const double sy : {-0.25, 0.25}) {
      const Vector3d back(screen_x - 0.75, sy * w, belt + 0.12);
      parts.push_back(make_box(pose_at(back), {0.12, 0.45, 0.5}, seat, kCls));
      if (sy < 0.0 || rng.bernoulli(0.5)) {  // the driver, and sometimes a passenger
        parts.push_back(make_ellipsoid(pose_at(back + Vector3d(0.15, 0.0, 0.4)),
                                       Vector3d(0.1, 0.09, 0.12), {0.35F, 0.0F}, kCls));
      }
    }
  } else {
    parts.push_back(make_box(pose_at({cabin_x, 0.0, 0.5 * (belt + h - roof)}),
                             {cabin_l, cabin_w, h - roof - belt}, glass, kCls));
    parts.push_back(
        make_box(pose_at({cabin_x, 0.0, h - 0.5 * roof}), {cabin_l, cabin_w, roof}, body, kCls));
  }
  for (const double sx : {-1.0, 1.0}) {
    for (const double sy : {-1.0, 1.0}) {
      parts.push_back(wheel({sx * axle, sy * (w / 2.0 - 0.11), r}, r, 0.2, tire, kCls));
    }
    parts.push_back(
        make_box(pose_at({sx * (l / 2.0 - 0.01), 0.0, 0.45}), {0.02, 0.5, 0.12}, plate, kCls));
  }
  return parts;
}

Parts build_pedestrian(Rng& rng, double variety) {
  constexpr auto kCls = io::PointClass::pedestrian;
  const PedestrianStyle style = variety > 0.0 && rng.bernoulli(variety)
                                    ? static_cast<PedestrianStyle>(rng.uniform_int(1, 2))
                                    : PedestrianStyle::adult;
  // KITTI Pedestrian statistics: h 1.76 / 0.11; l and w (0.84, 0.66) come from stride and arms.
  // KITTI labels children as pedestrians too.
  const double h = style == PedestrianStyle::child ? rng.normal_clamped(1.25, 0.12, 1.0, 1.45)
                                                   : rng.normal_clamped(1.75, 0.10, 1.45, 2.05);
  const double k = h / 1.75;
  const double build = rng.uniform(0.85, 1.2);
  const Material top{static_cast<float>(rng.uniform(0.12, 0.6)), 0.0F};
  const Material legs{static_cast<float>(rng.uniform(0.1, 0.5)), 0.0F};
  const Material skin{0.35F, 0.0F};
  const bool walking = rng.bernoulli(0.85);
  const double stride = walking ? rng.uniform(0.25, 0.55) * (rng.bernoulli(0.5) ? 1.0 : -1.0)
                                : rng.uniform(-0.08, 0.08);
  const double lean = rng.uniform(-0.04, 0.18);
  const double hip_z = 0.53 * h;
  const double shoulder_z = 0.82 * h;

  Parts parts;
  for (const double side : {-1.0, 1.0}) {
    const double swing = side * stride;
    const Vector3d hip(0.0, side * 0.09 * build * k, hip_z);
    const Vector3d foot = hip + hip_z * Vector3d(std::sin(swing), 0.0, -std::cos(swing));
    // The trailing leg bends at the knee; a standing leg stays nearly straight.
    const double bend = swing < 0.0 ? rng.uniform(0.02, 0.08) * h : 0.01 * h;
    const Vector3d knee = 0.5 * (hip + foot) + Vector3d(bend, 0.0, 0.0);
    parts.push_back(limb(hip, knee, 0.08 * build * k, legs, kCls));
    parts.push_back(limb(knee, foot, 0.06 * build * k, legs, kCls));
    parts.push_back(limb(foot + Vector3d(-0.05, 0.0, 0.04), foot + Vector3d(0.2 * k, 0.0, 0.04),
                         0.045, {0.1F, 0.0F}, kCls));
  }
  const Vector3d pelvis(0.0, 0.0, hip_z - 0.04 * h);
  const Vector3d neck(lean * (shoulder_z - hip_z), 0.0, shoulder_z);
  const Vector3d torso_axis = neck - pelvis;
  parts.push_back(make_ellipsoid(axis_pose(0.5 * (pelvis + neck), torso_axis),
                                 Vector3d(0.12 * build, 0.19 * build * k, 0.5 * torso_axis.norm()),
                                 top, kCls));
  if (style == PedestrianStyle::long_coat) {
    // A coat to below the knees hides the legs' shape down to the shins.
    const Vector3d hem(0.0, 0.0, 0.28 * h);
    const Vector3d waist = pelvis + Vector3d(0.0, 0.0, 0.12 * h);
    parts.push_back(make_ellipsoid(
        axis_pose(0.5 * (hem + waist), waist - hem),
        Vector3d(0.17 * build, 0.23 * build * k, 0.5 * (waist - hem).norm()), top, kCls));
  }
  const double head_r = 0.105 * k;
  parts.push_back(make_ellipsoid(pose_at(neck + Vector3d(0.03, 0.0, h - shoulder_z - head_r)),
                                 Vector3d(head_r, 0.9 * head_r, 1.1 * head_r), skin, kCls));
  const bool carrying = rng.bernoulli(0.3);  // one forearm raised: a phone, a bag, a cup
  for (const double side : {-1.0, 1.0}) {
    const double swing = -side * stride * rng.uniform(0.6, 1.2);
    const double abduct = rng.uniform(0.04, 0.22);
    const Vector3d shoulder = neck + Vector3d(0.0, side * (0.19 * build * k + 0.03), -0.03 * h);
    const Vector3d upper(std::sin(swing), side * std::sin(abduct),
                         -std::cos(swing) * std::cos(abduct));
    const Vector3d elbow = shoulder + 0.19 * h * upper.normalized();
    const double bend = (carrying && side > 0.0) ? rng.uniform(1.2, 1.8) : rng.uniform(0.0, 0.4);
    const Vector3d fore(std::sin(swing + bend), side * std::sin(abduct),
                        -std::cos(swing + bend) * std::cos(abduct));
    const Vector3d hand = elbow + 0.2 * h * fore.normalized();
    parts.push_back(limb(shoulder, elbow, 0.05 * build * k, top, kCls));
    parts.push_back(limb(elbow, hand, 0.042 * build * k, skin, kCls));
  }
  if (rng.bernoulli(0.25)) {
    const Vector3d back = 0.5 * (pelvis + neck) + Vector3d(-(0.12 * build + 0.08), 0.0, 0.05 * h);
    parts.push_back(make_box(pose_at(back), {0.16, 0.3 * build, 0.38 * k},
                             {static_cast<float>(rng.uniform(0.1, 0.5)), 0.0F}, kCls));
  }
  shift_to_ground(parts);
  return parts;
}

Bicycle build_bicycle(Rng& rng, double s, io::PointClass cls) {
  const Material frame{static_cast<float>(rng.uniform(0.3, 0.75)), 0.0F};
  const Material spokes{0.2F, 0.55F};  // a wheel is mostly air: many rays pass through
  const double r = 0.34 * s;
  const double base = 1.06 * s;
  const Vector3d rear(-base / 2.0, 0.0, r);
  const Vector3d front(base / 2.0, 0.0, r);
  const Vector3d head_top(0.42 * s, 0.0, 0.86 * s);
  const Vector3d head_bottom(0.46 * s, 0.0, 0.64 * s);
  Bicycle b;
  b.bb = Vector3d(0.0, 0.0, 0.29 * s);
  b.seat = Vector3d(-0.22 * s, 0.0, 0.92 * s);
  b.bar = Vector3d(0.4 * s, 0.0, 1.0 * s);
  b.bar_w = std::clamp(rng.normal(0.58, 0.05), 0.45, 0.7);
  Parts& parts = b.parts;
  parts.push_back(wheel(rear, r, 0.05, spokes, cls));
  parts.push_back(wheel(front, r, 0.05, spokes, cls));
  parts.push_back(rod(b.bb, b.seat, 0.04, frame, cls));
  parts.push_back(rod(b.seat + Vector3d(0.02, 0.0, -0.08 * s), head_top, 0.04, frame, cls));
  parts.push_back(rod(b.bb, head_bottom, 0.045, frame, cls));
  parts.push_back(rod(head_top, front, 0.035, frame, cls));
  parts.push_back(rod(rear, b.bb, 0.03, frame, cls));
  parts.push_back(rod(rear, b.seat + Vector3d(0.03, 0.0, -0.1 * s), 0.03, frame, cls));
  parts.push_back(rod(head_top, b.bar, 0.035, frame, cls));
  parts.push_back(make_box(pose_at(b.bar), {0.04, b.bar_w, 0.035}, frame, cls));
  parts.push_back(
      make_box(pose_at(b.seat + Vector3d(0.0, 0.0, 0.03)), {0.26, 0.14, 0.06}, {0.1F, 0.0F}, cls));
  return b;
}

Parts build_cyclist(Rng& rng, double variety) {
  constexpr auto kCls = io::PointClass::cyclist;
  const CyclistStyle style = variety > 0.0 && rng.bernoulli(variety)
                                 ? static_cast<CyclistStyle>(rng.uniform_int(1, 2))
                                 : CyclistStyle::leaning;
  // KITTI Cyclist statistics: l 1.76 / 0.18, w 0.60 / 0.12, h 1.74 / 0.09.
  const double s = rng.normal_clamped(1.0, 0.06, 0.86, 1.15);
  Bicycle bike = build_bicycle(rng, s, kCls);
  const Material rider{static_cast<float>(rng.uniform(0.12, 0.6)), 0.0F};
  const Material skin{0.35F, 0.0F};
  const Vector3d& bb = bike.bb;
  const Vector3d& seat = bike.seat;
  const Vector3d& bar = bike.bar;
  const double bar_w = bike.bar_w;
  Parts parts = std::move(bike.parts);

  // From sitting up to racing; an upright rider sits straight on a town bicycle.
  const double lean =
      style == CyclistStyle::upright ? rng.uniform(0.05, 0.3) : rng.uniform(0.35, 0.85);
  if (style == CyclistStyle::carrier) {
    // A box or a child seat on a rack over the rear wheel.
    const Vector3d rack(-0.42 * s, 0.0, 0.8 * s + 0.12);
    parts.push_back(make_box(pose_at(rack), {0.38 * s, 0.34, rng.uniform(0.2, 0.4)},
                             {static_cast<float>(rng.uniform(0.1, 0.6)), 0.0F}, kCls));
  }
  const Vector3d hip = seat + Vector3d(0.0, 0.0, 0.08 * s);
  const Vector3d neck = hip + 0.58 * s * Vector3d(std::sin(lean), 0.0, std::cos(lean));
  parts.push_back(make_ellipsoid(axis_pose(0.5 * (hip + neck), neck - hip),
                                 Vector3d(0.11 * s, 0.18 * s, 0.29 * s), rider, kCls));
  parts.push_back(
      make_ellipsoid(pose_at(neck + s * Vector3d(0.06 + 0.08 * std::sin(lean), 0.0, 0.16)),
                     Vector3d(0.12, 0.11, 0.12) * s, skin, kCls));
  const double crank = rng.uniform(0.0, 2.0 * kPi);
  for (const double side : {-1.0, 1.0}) {
    const Vector3d shoulder = neck + Vector3d(0.0, side * 0.18 * s, -0.03 * s);
    const Vector3d grip = bar + Vector3d(0.0, side * (bar_w / 2.0 - 0.04), 0.02);
    const Vector3d elbow = joint(shoulder, grip, 0.3 * s, 0.32 * s, Vector3d(-0.3, 0.0, -1.0));
    parts.push_back(limb(shoulder, elbow, 0.05 * s, rider, kCls));
    parts.push_back(limb(elbow, grip, 0.042 * s, skin, kCls));
    const double phase = crank + (side > 0.0 ? 0.0 : kPi);
    const Vector3d pedal =
        bb + Vector3d(0.17 * s * std::cos(phase), side * 0.1 * s, 0.17 * s * std::sin(phase));
    const Vector3d hip_side = hip + Vector3d(0.0, side * 0.1 * s, 0.0);
    const Vector3d knee = joint(hip_side, pedal, 0.46 * s, 0.47 * s, Vector3d::UnitX());
    parts.push_back(limb(hip_side, knee, 0.08 * s, rider, kCls));
    parts.push_back(limb(knee, pedal, 0.06 * s, rider, kCls));
  }
  return parts;
}

}  // namespace mixsup::sim::detail
