// Scene generation: a street layout (a road with sidewalks, sometimes a crossing road), its
// frontage (buildings, walls, fences, hedges), sidewalk furniture, parked vans and trucks, and
// the label objects, placed front to back without BEV overlaps.

#include "mixsup/sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <span>

#include "mixsup/geometry/footprint.hpp"
#include "mixsup/sim/rng.hpp"

#include "parts.hpp"

namespace mixsup::sim {
namespace {

using detail::Clutter;
using detail::Parts;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;
constexpr double kFrontage = 110.0;  // metres of street generated either way along each road
constexpr int kTries = 60;

// Coordinates along a road (u) and across it (v) to the world.
struct RoadFrame {
  RoadBand band;
  // Where along the road label objects go: a crossing road is seen only near the junction.
  double u_lo = 0.0;
  double u_hi = 0.0;
  [[nodiscard]] double random_u(Rng& rng) const { return rng.uniform(u_lo, u_hi); }
  [[nodiscard]] Eigen::Vector2d world(double u, double v) const {
    return band.along_x ? Eigen::Vector2d(u, v) : Eigen::Vector2d(v, u);
  }
  // Heading along the road, in the direction of increasing u (dir > 0) or against it.
  [[nodiscard]] double yaw(int dir) const {
    const double base = band.along_x ? 0.0 : kPi / 2.0;
    return dir > 0 ? base : base - kPi;
  }
  // Right-hand traffic: the lane side of travel in direction dir.
  [[nodiscard]] int traffic_dir(double v_offset) const {
    const bool right_of_centre = band.along_x ? v_offset < 0.0 : v_offset > 0.0;
    return right_of_centre ? 1 : -1;
  }
};

class World {
 public:
  World(Scene& scene, Rng& rng) : scene_(scene), rng_(rng) {}

  [[nodiscard]] bool free(const geometry::Box& box, double margin) const {
    geometry::Box grown = box;
    grown.l += static_cast<float>(2.0 * margin);
    grown.w += static_cast<float>(2.0 * margin);
    const geometry::BevFootprint f = geometry::bev_footprint(grown);
    return std::none_of(taken_.begin(), taken_.end(), [&](const geometry::BevFootprint& t) {
      return geometry::intersection_area(f, t) > 0.0;
    });
  }
  void take(const geometry::Box& box) { taken_.push_back(geometry::bev_footprint(box)); }

  // The parts moved to (x, y) on the ground with heading yaw.
  [[nodiscard]] Parts placed(const Parts& parts, double x, double y, double yaw) const {
    const auto z = static_cast<double>(
        ground_height(scene_.ground, static_cast<float>(x), static_cast<float>(y)));
    const Eigen::Isometry3d pose = detail::pose_at({x, y, z}, yaw);
    Parts out;
    out.reserve(parts.size());
    for (const Primitive& p : parts) {
      out.push_back(transformed(p, pose));
    }
    return out;
  }

  // Places background parts if their footprint (or the given one) is free.
  bool try_background(const Parts& parts, double x, double y, double yaw, double margin = 0.2) {
    const Parts world = placed(parts, x, y, yaw);
    const geometry::Box box = tight_box(world, yaw);
    if (!free(box, margin)) {
      return false;
    }
    take(box);
    add_background(world);
    return true;
  }
  void add_background(const Parts& world) {
    scene_.primitives.insert(scene_.primitives.end(), world.begin(), world.end());
  }

  bool try_object(io::ObjectType type, const Parts& parts, double x, double y, double yaw,
                  double range) {
    if (std::hypot(x, y) > range) {
      return false;
    }
    const Parts world = placed(parts, x, y, yaw);
    const geometry::Box box = tight_box(world, yaw);
    // The box centre, not the placement origin, must be in range: they differ for a walking
    // pedestrian or a loaded bicycle.
    if (std::hypot(box.x, box.y) > range || !free(box, 0.25)) {
      return false;
    }
    take(box);
    add_object(scene_, type, world, yaw);
    return true;
  }

  Scene& scene() { return scene_; }
  Rng& rng() { return rng_; }

 private:
  Scene& scene_;
  Rng& rng_;
  std::vector<geometry::BevFootprint> taken_;
};

double ground_under(const Scene& scene, double x, double y) {
  return ground_height(scene.ground, static_cast<float>(x), static_cast<float>(y));
}

// A box standing on the (tilted) ground over its whole footprint: sunk below the lowest corner.
Primitive standing_box(const Scene& scene, const RoadFrame& rf, double u, double v, double len,
                       double depth, double height, Material m, io::PointClass cls) {
  double base = 1e9;
  for (const double du : {-0.5 * len, 0.5 * len}) {
    for (const double dv : {-0.5 * depth, 0.5 * depth}) {
      const Eigen::Vector2d p = rf.world(u + du, v + dv);
      base = std::min(base, ground_under(scene, p.x(), p.y()));
    }
  }
  base -= 0.3;
  const Eigen::Vector2d c = rf.world(u, v);
  return make_box(detail::pose_at({c.x(), c.y(), base + 0.5 * (height + 0.3)}, rf.yaw(1)),
                  {len, depth, height + 0.3}, m, cls);
}

// Buildings, walls, fences, hedges and open ground behind one side of a road.
void frontage(World& w, const ScenePreset& preset, const RoadFrame& rf, double side,
              std::optional<std::pair<double, double>> skip) {
  Rng& rng = w.rng();
  Scene& scene = w.scene();
  const RoadBand& b = rf.band;
  const double edge = b.centre + side * (b.half_width + b.sidewalk);
  // Frontage claims its ground, so that nothing is placed inside a wall.
  const auto put = [&](const Primitive& p) {
    scene.primitives.push_back(p);
    w.take(tight_box(std::span(&p, 1), rf.yaw(1)));
  };
  double u = -kFrontage;
  while (u < kFrontage) {
    double len = rng.uniform(6.0, 30.0);
    if (skip && u + len > skip->first && u < skip->second) {
      len = skip->first - u;
      if (len < 2.0) {
        u = skip->second;
        continue;
      }
    }
    const double um = u + 0.5 * len;
    const double setback = rng.uniform(0.0, 3.0);
    const double line = edge + side * setback;
    const double kind = rng.uniform();
    if (kind < preset.building_share) {
      const double depth = rng.uniform(8.0, 20.0);
      const double height = rng.uniform(4.0, 22.0);
      const Material m{static_cast<float>(rng.uniform(0.2, 0.6)), 0.0F};
      put(standing_box(scene, rf, um, line + side * 0.5 * depth, len, depth, height, m,
                       io::PointClass::building));
    } else {
      const double rest = rng.uniform();
      if (rest < 0.3) {  // a wall
        const Material m{static_cast<float>(rng.uniform(0.2, 0.5)), 0.0F};
        put(standing_box(scene, rf, um, line, len, 0.3, rng.uniform(1.0, 2.5), m,
                         io::PointClass::building));
      } else if (rest < 0.6) {  // a fence: posts, two rails and a see-through mesh
        const double h = rng.uniform(1.2, 1.9);
        const Material metal{0.45F, 0.0F};
        for (double p = u + 0.2; p < u + len; p += 2.5) {
          const Eigen::Vector2d c = rf.world(p, line);
          const double z = ground_under(scene, c.x(), c.y());
          put(make_cylinder(detail::pose_at({c.x(), c.y(), z + 0.5 * h}), 0.04, h, metal,
                            io::PointClass::fence));
        }
        for (const double frac : {0.3, 0.97}) {
          const Eigen::Vector2d c = rf.world(um, line);
          const double z = ground_under(scene, c.x(), c.y()) + frac * h;
          put(make_box(detail::pose_at({c.x(), c.y(), z}, rf.yaw(1)), {len, 0.05, 0.05}, metal,
                       io::PointClass::fence));
        }
        put(standing_box(scene, rf, um, line, len, 0.02, h, {0.3F, 0.75F}, io::PointClass::fence));
      } else if (rest < 0.8) {  // a hedge
        put(standing_box(scene, rf, um, line + side * 0.5, len, rng.uniform(0.6, 1.2),
                         rng.uniform(0.8, 1.8), {0.4F, 0.2F}, io::PointClass::vegetation));
      }
      // Open ground (and what stands behind walls and fences): bushes, and a building further
      // back now and then.
      const int bushes = rng.uniform_int(0, 3);
      for (int i = 0; i < bushes; ++i) {
        const Eigen::Vector2d c =
            rf.world(u + rng.uniform(0.0, len), line + side * rng.uniform(1.0, 4.0));
        w.try_background(detail::build_bush(rng), c.x(), c.y(), 0.0, 0.0);
      }
      if (rng.bernoulli(0.5)) {
        const double depth = rng.uniform(8.0, 16.0);
        put(standing_box(scene, rf, um, line + side * (rng.uniform(5.0, 12.0) + 0.5 * depth), len,
                         depth, rng.uniform(4.0, 15.0),
                         {static_cast<float>(rng.uniform(0.2, 0.6)), 0.0F},
                         io::PointClass::building));
      }
    }
    u += len + rng.uniform(0.0, 3.0);
  }
}

// Lights, trees, signs and clutter on one sidewalk.
void furniture(World& w, const ScenePreset& preset, const RoadFrame& rf, double side) {
  Rng& rng = w.rng();
  const RoadBand& b = rf.band;
  const double kerb = b.centre + side * b.half_width;
  const auto on_sidewalk = [&](const Eigen::Vector2d& c) {
    return surface_at(w.scene().ground, static_cast<float>(c.x()), static_cast<float>(c.y())) ==
           Surface::sidewalk;
  };
  // Yaws that face across the road (towards the traffic side) and along it.
  const double towards_road = rf.yaw(1) + (side > 0 ? -kPi / 2.0 : kPi / 2.0);
  for (double u = -kFrontage + rng.uniform(0.0, 30.0); u < kFrontage;
       u += rng.uniform(25.0, 40.0)) {
    const Eigen::Vector2d c = rf.world(u, kerb + side * 0.5);
    if (on_sidewalk(c)) {
      w.try_background(detail::build_street_light(rng, towards_road), c.x(), c.y(), 0.0);
    }
  }
  if (preset.tree_spacing > 0.0) {
    const double inset = b.sidewalk > 3.5 ? 1.2 : b.sidewalk + 1.5;
    for (double u = -kFrontage + rng.uniform(0.0, preset.tree_spacing); u < kFrontage;
         u += preset.tree_spacing * rng.uniform(0.6, 1.4)) {
      const Eigen::Vector2d c = rf.world(u, kerb + side * inset);
      if (rng.bernoulli(0.75) && surface_at(w.scene().ground, static_cast<float>(c.x()),
                                            static_cast<float>(c.y())) != Surface::road) {
        // Only the trunk claims ground: crowns overhang the sidewalk above head height.
        const Parts tree = detail::build_tree(rng);
        const Parts world = w.placed(tree, c.x(), c.y(), 0.0);
        const geometry::Box trunk = tight_box(std::span(world).first(1), 0.0);
        if (w.free(trunk, 0.3)) {
          w.take(trunk);
          w.add_background(world);
        }
      }
    }
  }
  for (double u = -kFrontage + rng.uniform(0.0, 60.0); u < kFrontage;
       u += rng.uniform(30.0, 80.0)) {
    const Eigen::Vector2d c = rf.world(u, kerb + side * 0.4);
    if (on_sidewalk(c)) {
      w.try_background(detail::build_sign(rng, rf.yaw(side > 0 ? 1 : -1)), c.x(), c.y(), 0.0);
    }
  }
  constexpr double kClutterReach = 80.0;
  const int n = static_cast<int>(
      std::lround(preset.clutter_per_100m * 2.0 * kClutterReach / 100.0 * rng.uniform(0.7, 1.3)));
  for (int i = 0; i < n; ++i) {
    const Clutter kind =
        detail::kStreetClutter[rng.uniform_int(0, std::size(detail::kStreetClutter) - 1)];
    const Parts parts = detail::build_clutter(kind, rng);
    for (int t = 0; t < 5; ++t) {
      const Eigen::Vector2d c = rf.world(rng.uniform(-kClutterReach, kClutterReach),
                                         kerb + side * rng.uniform(0.4, b.sidewalk - 0.4));
      if (on_sidewalk(c) &&
          w.try_background(parts, c.x(), c.y(), rf.yaw(rng.bernoulli(0.5) ? 1 : -1))) {
        break;
      }
    }
  }
}

struct Spot {
  double x;
  double y;
  double yaw;
};

Spot spot(const RoadFrame& rf, double u, double v_offset, double yaw) {
  const Eigen::Vector2d c = rf.world(u, rf.band.centre + v_offset);
  return {c.x(), c.y(), yaw};
}

const RoadFrame& pick_road(Rng& rng, const std::vector<RoadFrame>& roads, double main_share) {
  return roads.size() > 1 && !rng.bernoulli(main_share) ? roads[1] : roads[0];
}

// A parked or moving vehicle's spot; w is its width.
Spot vehicle_spot(Rng& rng, const RoadFrame& rf, double w, bool parked) {
  const RoadBand& b = rf.band;
  const double u = rf.random_u(rng);
  double v = 0.0;
  if (parked) {
    const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
    v = side * (b.half_width - 0.5 * w - rng.uniform(0.15, 0.45));
  } else {
    const double width = 2.0 * b.half_width;
    const int lanes = std::max(2, static_cast<int>(width / 3.2));
    const int lane = rng.uniform_int(0, lanes - 1);
    v = -b.half_width + (lane + 0.5) * width / lanes + rng.uniform(-0.3, 0.3);
  }
  int dir = rf.traffic_dir(v);
  if (parked && rng.bernoulli(0.1)) {
    dir = -dir;
  }
  return spot(rf, u, v, rf.yaw(dir) + rng.normal(0.0, parked ? 0.04 : 0.03));
}

void place_cars(World& w, const ScenePreset& preset, const std::vector<RoadFrame>& roads, int n) {
  Rng& rng = w.rng();
  for (int i = 0; i < n; ++i) {
    const Parts car = detail::build_car(rng, preset.variety, preset.cars_have_a_front);
    const double width = tight_box(car, 0.0).w;
    for (int t = 0; t < kTries; ++t) {
      const RoadFrame& rf = pick_road(rng, roads, 0.75);
      const double mode = rng.uniform();
      Spot s{};
      if (mode < 0.9) {
        s = vehicle_spot(rng, rf, width, mode >= 0.45);
      } else {  // turning or manoeuvring: any heading
        s = spot(rf, rf.random_u(rng),
                 rng.uniform(-rf.band.half_width + 1.0, rf.band.half_width - 1.0),
                 rng.uniform(-kPi, kPi));
      }
      if (w.try_object(io::ObjectType::car, car, s.x, s.y, s.yaw, preset.object_range)) {
        // A van (or, in a world with variety, a trailer or a skip) parked just ahead or behind:
        // car-sized clutter beside a car.
        if (mode >= 0.45 && mode < 0.9 && rng.bernoulli(0.5 * preset.lookalike_probability)) {
          const Clutter kind =
              preset.variety > 0.0
                  ? detail::kCarSized[rng.uniform_int(0, std::size(detail::kCarSized) - 1)]
                  : Clutter::van;
          const Parts van = detail::build_clutter(kind, rng);
          const double gap = (rng.bernoulli(0.5) ? 1.0 : -1.0) * rng.uniform(5.5, 8.0);
          w.try_background(van, s.x + gap * std::cos(s.yaw), s.y + gap * std::sin(s.yaw), s.yaw,
                           0.25);
        }
        break;
      }
    }
  }
}

// Vans and trucks, or (car_sized) trailers and skips, parked or on the move.
void place_vans(World& w, const std::vector<RoadFrame>& roads, int n, bool car_sized = false) {
  Rng& rng = w.rng();
  for (int i = 0; i < n; ++i) {
    const Clutter kind = car_sized ? (rng.bernoulli(0.5) ? Clutter::trailer : Clutter::skip)
                                   : (rng.bernoulli(0.3) ? Clutter::truck : Clutter::van);
    const Parts van = detail::build_clutter(kind, rng);
    const double width = tight_box(van, 0.0).w;
    for (int t = 0; t < kTries; ++t) {
      const Spot s = vehicle_spot(rng, pick_road(rng, roads, 0.75), width, rng.bernoulli(0.7));
      if (w.try_background(van, s.x, s.y, s.yaw, 0.25)) {
        break;
      }
    }
  }
}

// One of kinds (pedestrian-sized things near a pedestrian, parked bicycles near a cyclist).
void lookalike_near(World& w, const Spot& s, std::span<const Clutter> kinds) {
  Rng& rng = w.rng();
  const Clutter kind =
      kinds[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(kinds.size()) - 1))];
  const Parts parts = detail::build_clutter(kind, rng);
  for (int t = 0; t < 8; ++t) {
    // Beside or behind the object as seen from the sensor: a look-alike should confuse the
    // classifier, not hide the object.
    const double a = std::atan2(-s.y, -s.x) + rng.uniform(kPi / 3.0, 5.0 * kPi / 3.0);
    const double d = rng.uniform(0.8, 2.5);
    const double x = s.x + d * std::cos(a);
    const double y = s.y + d * std::sin(a);
    if (surface_at(w.scene().ground, static_cast<float>(x), static_cast<float>(y)) !=
            Surface::road &&
        w.try_background(parts, x, y, rng.uniform(-kPi, kPi), 0.1)) {
      return;
    }
  }
}

void place_cyclists(World& w, const ScenePreset& preset, const std::vector<RoadFrame>& roads,
                    int n) {
  Rng& rng = w.rng();
  for (int i = 0; i < n; ++i) {
    const Parts bike = detail::build_cyclist(rng, preset.variety);
    for (int t = 0; t < kTries; ++t) {
      const RoadFrame& rf = pick_road(rng, roads, 0.8);
      const RoadBand& b = rf.band;
      const double u = rf.random_u(rng);
      const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
      const double mode = rng.uniform();
      Spot s{};
      if (mode < 0.65) {  // riding near the kerb with the traffic
        const double v = side * (b.half_width - rng.uniform(0.5, 1.1));
        s = spot(rf, u, v, rf.yaw(rf.traffic_dir(v)) + rng.normal(0.0, 0.08));
      } else if (mode < 0.85) {  // on the sidewalk, either way
        s = spot(rf, u, side * (b.half_width + rng.uniform(0.5, b.sidewalk - 0.5)),
                 rf.yaw(rng.bernoulli(0.5) ? 1 : -1) + rng.normal(0.0, 0.1));
      } else {  // crossing
        s = spot(rf, u, rng.uniform(-b.half_width + 1.0, b.half_width - 1.0),
                 rf.yaw(1) + side * kPi / 2.0 + rng.normal(0.0, 0.3));
      }
      if (w.try_object(io::ObjectType::cyclist, bike, s.x, s.y, s.yaw, preset.object_range)) {
        if (rng.bernoulli(preset.lookalike_probability)) {
          constexpr Clutter kParked[] = {Clutter::bicycles};
          lookalike_near(w, s, kParked);
        }
        break;
      }
    }
  }
}

void place_pedestrians(World& w, const ScenePreset& preset, const std::vector<RoadFrame>& roads,
                       int n) {
  Rng& rng = w.rng();
  int placed = 0;
  while (placed < n) {
    const Parts ped = detail::build_pedestrian(rng, preset.variety);
    std::optional<Spot> at;
    for (int t = 0; t < kTries && !at; ++t) {
      const RoadFrame& rf = pick_road(rng, roads, 0.7);
      const RoadBand& b = rf.band;
      const double u = rf.random_u(rng);
      const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
      const double mode = rng.uniform();
      Spot s{};
      if (mode < 0.75) {
        const double yaw = rng.bernoulli(0.6)
                               ? rf.yaw(rng.bernoulli(0.5) ? 1 : -1) + rng.normal(0.0, 0.25)
                               : rng.uniform(-kPi, kPi);
        s = spot(rf, u, side * (b.half_width + rng.uniform(0.3, b.sidewalk - 0.3)), yaw);
      } else if (mode < 0.95) {
        s = spot(rf, u, rng.uniform(-b.half_width + 0.5, b.half_width - 0.5),
                 rf.yaw(1) + side * kPi / 2.0 + rng.normal(0.0, 0.4));
      } else {
        s = spot(rf, u, side * (b.half_width + b.sidewalk + rng.uniform(0.5, 3.0)),
                 rng.uniform(-kPi, kPi));
      }
      if (w.try_object(io::ObjectType::pedestrian, ped, s.x, s.y, s.yaw, preset.object_range)) {
        at = s;
      }
    }
    ++placed;
    if (!at) {
      continue;
    }
    if (rng.bernoulli(preset.lookalike_probability)) {
      lookalike_near(w, *at, detail::kPedestrianSized);
    }
    if (placed < n && rng.bernoulli(preset.group_probability)) {  // walking side by side
      const Parts friend_parts = detail::build_pedestrian(rng, preset.variety);
      const double d = rng.uniform(0.7, 1.2) * (rng.bernoulli(0.5) ? 1.0 : -1.0);
      const double yaw = at->yaw + rng.normal(0.0, 0.2);
      if (w.try_object(io::ObjectType::pedestrian, friend_parts, at->x - d * std::sin(at->yaw),
                       at->y + d * std::cos(at->yaw), yaw, preset.object_range)) {
        ++placed;
      }
    }
  }
}

}  // namespace

void add_object(Scene& scene, io::ObjectType type, std::span<const Primitive> parts, double yaw) {
  SceneObject obj;
  obj.type = type;
  obj.instance_id = static_cast<std::int32_t>(scene.objects.size());
  obj.first = static_cast<std::uint32_t>(scene.primitives.size());
  obj.count = static_cast<std::uint32_t>(parts.size());
  obj.box = tight_box(parts, yaw);
  for (Primitive p : parts) {
    p.instance = obj.instance_id;
    scene.primitives.push_back(p);
  }
  scene.objects.push_back(obj);
}

Scene make_scene(const ScenePreset& preset, std::uint64_t seed) {
  Rng rng(mix_seed(seed, 0));
  Scene scene;
  scene.preset = preset.name;
  scene.seed = seed;
  scene.appearance = preset.appearance;
  Ground& g = scene.ground;
  if (preset.appearance == Appearance::kitti) {
    // Fitted to the ground of the real frames (README "Appearance"): KITTI's asphalt reads
    // about as bright as its pavements and verges, and barely darkens at grazing incidence.
    g.road = {0.27F, 0.0F};
    g.marking = {0.6F, 0.0F};
    g.sidewalk = {0.3F, 0.0F};
    g.terrain = {0.31F, 0.05F};
  }
  g.slope_x = static_cast<float>(rng.uniform(-preset.max_slope, preset.max_slope));
  g.slope_y = static_cast<float>(rng.uniform(-preset.max_slope, preset.max_slope));
  g.curb_height = static_cast<float>(rng.uniform(0.1, 0.18));

  // The ego car drives in a right-hand lane of the main road, so the road extends further left.
  RoadBand main;
  const double width = rng.uniform(7.0, 12.0);
  main.half_width = static_cast<float>(width / 2.0);
  main.centre = static_cast<float>(rng.uniform(0.2, 0.32) * width);
  main.sidewalk = static_cast<float>(rng.uniform(2.5, 5.0));
  g.roads.push_back(main);
  const double range = preset.object_range;
  std::vector<RoadFrame> roads{{main, -range, range}};
  if (rng.bernoulli(preset.cross_street_probability)) {
    RoadBand cross;
    cross.along_x = false;
    cross.centre = static_cast<float>((rng.bernoulli(0.6) ? 1.0 : -1.0) * rng.uniform(12.0, 45.0));
    cross.half_width = static_cast<float>(rng.uniform(3.0, 5.0));
    cross.sidewalk = static_cast<float>(rng.uniform(2.0, 4.0));
    g.roads.push_back(cross);
    constexpr double kJunctionReach = 30.0;
    roads.push_back({cross, main.centre - kJunctionReach, main.centre + kJunctionReach});
  }

  World w(scene, rng);
  // The ego vehicle under the sensor.
  w.take({-0.8F, 0.0F, 0.8F, 4.8F, 2.0F, 1.6F, 0.0F});
  for (const RoadFrame& rf : roads) {
    const RoadFrame* other = nullptr;
    for (const RoadFrame& o : roads) {
      if (&o != &rf) {
        other = &o;
      }
    }
    std::optional<std::pair<double, double>> skip;
    if (other != nullptr) {
      const RoadBand& ob = other->band;
      // Along the crossing road, keep clear of the main road's frontage too.
      const double reach = ob.half_width + ob.sidewalk + (rf.band.along_x ? 0.5 : 22.0);
      skip = std::pair(ob.centre - reach, ob.centre + reach);
    }
    for (const int side : {-1, 1}) {
      frontage(w, preset, rf, side, skip);
      furniture(w, preset, rf, side);
    }
  }
  const auto count = [&](CountRange r) { return rng.uniform_int(r.min, std::max(r.min, r.max)); };
  const int n_cars = count(preset.cars);
  const int n_peds = count(preset.pedestrians);
  const int n_cyc = count(preset.cyclists);
  const int n_vans = count(preset.parked_vans);
  place_cars(w, preset, roads, n_cars);
  place_vans(w, roads, n_vans);
  if (preset.car_lookalikes.max > 0) {  // drawn only when asked for: other worlds stay as they were
    place_vans(w, roads, count(preset.car_lookalikes), /*car_sized=*/true);
  }
  place_cyclists(w, preset, roads, n_cyc);
  place_pedestrians(w, preset, roads, n_peds);
  return scene;
}

}  // namespace mixsup::sim
