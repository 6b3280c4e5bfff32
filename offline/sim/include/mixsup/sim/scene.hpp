#pragma once
// The synthetic street world: a ground surface with roads, curbs and sidewalks, static
// background (buildings, walls, fences, vegetation, poles, signs, clutter) and the label
// objects (cars, pedestrians, cyclists), all as primitives. The world frame has the LiDAR's x
// and y; z = 0 is the road surface under the sensor (the sensor sits at SensorConfig's mount
// height above it). Presets and the rules of placement: offline/sim/README.md.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mixsup/geometry/box.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/sim/primitive.hpp"

namespace mixsup::sim {

struct CountRange {
  int min = 0;
  int max = 0;  // inclusive; each frame draws its count uniformly from [min, max]
};

// What a scene is made of. Counts are targets: a placement that finds no free spot in 60 tries
// is skipped (rare; the tests check the presets reach their ranges).
// How a surface's reflectivity becomes intensity (README "Appearance"). lambertian: reflectivity
// x |cos(incidence)|, continuous (the older worlds). kitti: fitted to the real KITTI frames'
// statistics per group, with their zeros and their quantisation to hundredths.
enum class Appearance : std::uint8_t { lambertian, kitti };

struct ScenePreset {
  std::string name;
  CountRange cars{8, 14};
  CountRange pedestrians{3, 7};
  CountRange cyclists{1, 3};
  CountRange parked_vans{1, 3};           // vans and trucks: clutter, not label objects
  double object_range = 70.0;             // label objects lie within this BEV distance
  double cross_street_probability = 0.5;  // a second road crossing the ego road
  double building_share = 0.65;           // frontage share with buildings (rest: walls...)
  double tree_spacing = 12.0;             // mean metres between street trees; 0: none
  double clutter_per_100m = 10.0;         // bins, bollards, benches... per 100 m of sidewalk
  double lookalike_probability = 0.5;     // a pedestrian or car gets a look-alike beside it
  double group_probability = 0.3;         // a pedestrian brings a companion
  double max_slope = 0.02;                // ground gradient per axis (dz/dx, dz/dy)
  // Semantic variety (README "Variety"): the share of label objects in a rarer form (estates,
  // SUVs, convertibles; children, long coats; upright riders, loaded racks), and car-sized
  // look-alikes (trailers, skips) parked or driven on the roads. Zero draws nothing, so a world
  // without them is the same as before they existed.
  double variety = 0.0;
  CountRange car_lookalikes{0, 0};
  // Cars whose front differs from their back (bonnet, raked windscreen, tail lights), so that a
  // heading's sign can be learnt; false keeps the older worlds' symmetric cars.
  bool cars_have_a_front = false;
  Appearance appearance = Appearance::lambertian;
};

// Valid names, in the order the README lists them.
[[nodiscard]] std::span<const std::string_view> preset_names() noexcept;
// Throws std::invalid_argument naming the valid presets when name is unknown.
[[nodiscard]] ScenePreset preset(std::string_view name);

// A road is a band of the plane, |y - centre| <= half_width (along x) or |x - centre| <=
// half_width (along y), with a raised sidewalk of the given width on either side.
struct RoadBand {
  bool along_x = true;
  float centre = 0.0F;
  float half_width = 4.0F;
  float sidewalk = 3.0F;
};

enum class Surface : std::uint8_t { road, sidewalk, terrain };

// Everything off the road is raised by curb_height; the whole surface tilts by the slopes.
struct Ground {
  bool enabled = true;
  float slope_x = 0.0F;  // dz/dx
  float slope_y = 0.0F;  // dz/dy
  float curb_height = 0.15F;
  std::vector<RoadBand> roads;
  Material road{0.12F, 0.0F};
  Material marking{0.65F, 0.0F};
  Material sidewalk{0.25F, 0.0F};
  Material terrain{0.35F, 0.05F};
};

struct GroundHit {
  float t = kNoHit;
  Surface surface = Surface::terrain;
  bool marking = false;  // a painted lane line
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
};

[[nodiscard]] Surface surface_at(const Ground& ground, float x, float y) noexcept;
[[nodiscard]] float ground_height(const Ground& ground, float x, float y) noexcept;
// Exact first hit of the ray with the stepped ground (road, curb faces, raised tops) in
// (0, t_max); t = kNoHit if none.
[[nodiscard]] GroundHit intersect_ground(const Ground& ground, const Eigen::Vector3f& origin,
                                         const Eigen::Vector3f& dir, float t_max) noexcept;

struct SceneObject {
  io::ObjectType type = io::ObjectType::car;
  std::int32_t instance_id = -1;
  geometry::Box box{};      // world frame: the tight box of its primitives
  std::uint32_t first = 0;  // its primitives are primitives[first, first + count)
  std::uint32_t count = 0;
};

struct Scene {
  std::string preset;
  std::uint64_t seed = 0;
  Appearance appearance = Appearance::lambertian;
  Ground ground;
  std::vector<Primitive> primitives;
  std::vector<SceneObject> objects;
};

[[nodiscard]] Scene make_scene(const ScenePreset& preset, std::uint64_t seed);

// Adds a label object made of parts (instance ids are set here); its box is their tight box
// with heading yaw. For hand-built test scenes.
void add_object(Scene& scene, io::ObjectType type, std::span<const Primitive> parts, double yaw);

}  // namespace mixsup::sim
