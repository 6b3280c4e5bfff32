#pragma once
// Separability-Aware Refinement (docs/method.md section 5): the point cloud's own geometry
// repairs lifted masks.
//   1. Connected components over the foreground points (class code != 0): two points link when
//      closer than max(range_factor * range, tau), tau = tau_vehicle when both are vehicle
//      kinds, else tau_other, range = the larger of their distances from the sensor; points of
//      different classes never link, but vehicle kinds (Car, Van, Truck, Tram) link each other.
//   2. Split: each mask keeps only its points in the component holding most of them (ties: the
//      component whose first point comes first); its other points become "none".
//   3. Merge: each component takes its most frequent mask id ("none" included; ties to the
//      lower id, so "none" wins a tie) and all its points become that instance, or are dropped
//      as a false positive when the id is "none". The instance's class is that of its mask.
// Neighbours are searched in a hashed voxel grid of tau_vehicle cells.

#include <cstdint>
#include <span>
#include <vector>

#include "mixsup/autolabel/lift.hpp"
#include "mixsup/geometry/point.hpp"

namespace mixsup::autolabel {

struct SarConfig {
  float range_factor = 0.04F;
  float tau_vehicle = 1.0F;  // metres
  float tau_other = 0.65F;
};

// Scratch kept between frames so a long run does not reallocate per frame.
struct SarScratch {
  std::vector<std::uint32_t> fg;     // foreground point ids
  std::vector<std::uint64_t> keys;   // voxel key per foreground point
  std::vector<std::uint32_t> order;  // foreground slots sorted by key
  std::vector<std::uint64_t> table_key;
  std::vector<std::uint32_t> table_start;
  std::vector<std::uint32_t> table_count;
  std::vector<std::uint32_t> parent;  // union-find over foreground slots
  std::vector<float> reach;           // link distance of each slot
};

// Component id (the smallest foreground point id in it) per point, -1 for background.
[[nodiscard]] std::vector<std::int32_t> connected_components(
    std::span<const geometry::Point> points, std::span<const std::uint8_t> cls,
    const SarConfig& config, SarScratch& scratch);

[[nodiscard]] Segments refine(std::span<const geometry::Point> points, const PointMasks& lifted,
                              const SarConfig& config, SarScratch& scratch);
[[nodiscard]] Segments refine(std::span<const geometry::Point> points, const PointMasks& lifted,
                              const SarConfig& config = {});

}  // namespace mixsup::autolabel
