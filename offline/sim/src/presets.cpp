#include <array>
#include <stdexcept>
#include <string>

#include "mixsup/sim/scene.hpp"

namespace mixsup::sim {
namespace {

constexpr std::array<std::string_view, 5> kNames{"default", "easy", "dense", "varied", "street"};

}  // namespace

std::span<const std::string_view> preset_names() noexcept {
  return kNames;
}

ScenePreset preset(std::string_view name) {
  ScenePreset p;
  p.name = std::string(name);
  if (name == "default") {
    return p;  // the defaults of ScenePreset are the default preset
  }
  if (name == "easy") {
    p.cars = {5, 9};
    p.pedestrians = {1, 3};
    p.cyclists = {1, 2};
    p.parked_vans = {0, 1};
    p.object_range = 45.0;
    p.cross_street_probability = 0.3;
    p.tree_spacing = 25.0;
    p.clutter_per_100m = 3.0;
    p.lookalike_probability = 0.1;
    p.group_probability = 0.1;
    p.max_slope = 0.01;
    return p;
  }
  if (name == "dense") {
    p.cars = {14, 22};
    p.pedestrians = {5, 10};
    p.cyclists = {3, 6};
    p.parked_vans = {2, 5};
    p.object_range = 80.0;
    p.cross_street_probability = 0.8;
    p.building_share = 0.8;
    p.tree_spacing = 8.0;
    p.clutter_per_100m = 20.0;
    p.lookalike_probability = 0.8;
    p.group_probability = 0.5;
    return p;
  }
  if (name == "varied") {
    // default's counts with more variety in what the classes and their look-alikes look like:
    // harder in semantics. Sizes stay KITTI's, but for children (smaller pedestrians).
    p.variety = 0.4;
    p.car_lookalikes = {2, 5};
    p.clutter_per_100m = 16.0;
    p.lookalike_probability = 0.8;
    return p;
  }
  if (name == "street") {
    // Issue 21's world: varied's forms and look-alikes, cars with a front, the appearance of
    // the real KITTI frames, and more of the background that fills real frames with false
    // positives (walls, fences, hedges and bushes instead of buildings; trees closer together).
    p.variety = 0.4;
    p.car_lookalikes = {2, 5};
    p.clutter_per_100m = 16.0;
    p.lookalike_probability = 0.8;
    p.building_share = 0.45;
    p.tree_spacing = 9.0;
    p.cars_have_a_front = true;
    p.appearance = Appearance::kitti;
    return p;
  }
  std::string valid;
  for (const std::string_view n : kNames) {
    valid += valid.empty() ? "" : ", ";
    valid += n;
  }
  throw std::invalid_argument("unknown scene preset '" + std::string(name) +
                              "' (valid presets: " + valid + ")");
}

}  // namespace mixsup::sim
