#pragma once
// Builders of the things a scene is made of, each in its own frame: x forward (the heading),
// y left, z up, z = 0 on the ground under it. make_scene() places them.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mixsup/sim/primitive.hpp"
#include "mixsup/sim/rng.hpp"

namespace mixsup::sim::detail {

using Parts = std::vector<Primitive>;

[[nodiscard]] Eigen::Isometry3d pose_at(const Eigen::Vector3d& t, double yaw = 0.0);
// A pose at centre whose local z axis points along axis (any length but zero).
[[nodiscard]] Eigen::Isometry3d axis_pose(const Eigen::Vector3d& centre,
                                          const Eigen::Vector3d& axis);
// An ellipsoid or a square-section box spanning the segment from a to b.
[[nodiscard]] Primitive limb(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius,
                             Material m, io::PointClass cls);
[[nodiscard]] Primitive rod(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double thickness,
                            Material m, io::PointClass cls);

// Label classes; sizes follow KITTI's distributions (README). With probability variety an object
// takes one of its rarer forms (uniformly); variety 0 draws nothing for it.
enum class CarStyle { saloon, estate, suv, open_top };
enum class PedestrianStyle { adult, child, long_coat };
enum class CyclistStyle { leaning, upright, carrier };
// front: the car of README "Cars with a front" (bonnet, raked windscreen, tail lights).
[[nodiscard]] Parts build_car(Rng& rng, double variety = 0.0, bool front = false);
[[nodiscard]] Parts build_pedestrian(Rng& rng, double variety = 0.0);
[[nodiscard]] Parts build_cyclist(Rng& rng, double variety = 0.0);

// A bicycle of scale s (1: KITTI's mean cyclist) and where a rider's body meets it. Without a
// rider it is clutter: KITTI labels only ridden bicycles as cyclists.
struct Bicycle {
  Parts parts;
  Eigen::Vector3d bb;    // bottom bracket (the pedals' axis)
  Eigen::Vector3d seat;  // top of the seat post
  Eigen::Vector3d bar;   // handlebar centre
  double bar_w = 0.58;
};
[[nodiscard]] Bicycle build_bicycle(Rng& rng, double s, io::PointClass cls);

// Background that looks like the classes at LiDAR resolution.
// statue: a human figure on a plinth (a pedestrian look-alike); bicycles: one to four parked
// bicycles side by side (cyclist look-alikes).
enum class Clutter {
  bin,
  bollard,
  mailbox,
  hydrant,
  bench,
  ticket_machine,
  statue,
  bicycles,
  van,
  truck,
  trailer,
  skip
};
inline constexpr Clutter kPedestrianSized[] = {
    Clutter::bin,     Clutter::bollard,        Clutter::mailbox,
    Clutter::hydrant, Clutter::ticket_machine, Clutter::statue};
inline constexpr Clutter kStreetClutter[] = {
    Clutter::bin,   Clutter::bollard,        Clutter::mailbox, Clutter::hydrant,
    Clutter::bench, Clutter::ticket_machine, Clutter::statue,  Clutter::bicycles};
// Car-sized look-alikes: a box trailer and a builder's skip (only in worlds with variety).
inline constexpr Clutter kCarSized[] = {Clutter::van, Clutter::trailer, Clutter::skip};
[[nodiscard]] Parts build_clutter(Clutter kind, Rng& rng);

// Static background.
[[nodiscard]] Parts build_tree(Rng& rng);
[[nodiscard]] Parts build_bush(Rng& rng);
[[nodiscard]] Parts build_street_light(Rng& rng, double arm_yaw);
[[nodiscard]] Parts build_sign(Rng& rng, double face_yaw);

}  // namespace mixsup::sim::detail
