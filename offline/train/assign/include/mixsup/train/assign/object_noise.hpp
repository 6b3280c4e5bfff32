#pragma once
// Per-object noise (SECOND's ground-truth noise): every box label of a sample, with its points,
// is moved by a random BEV translation and turned about its own centre by a random angle. With
// 1 % or 10 % of the objects labelled as boxes, the regression head sees the same few hundred
// objects over and over; the noise makes each pass a slightly different pose of them.

#include <cstdint>
#include <numbers>

#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train {

struct ObjectNoiseConfig {
  bool enabled = false;
  double translation_std = 0.25;                  // metres, per BEV axis (N(0, std))
  double max_rotation = std::numbers::pi / 20.0;  // about the box's own z axis, U[-max, max]
  std::uint32_t tries = 50;  // draws per box until one is free; else the box stays put
};

struct ObjectNoiseReport {
  std::uint32_t moved = 0;  // boxes that took a draw
  std::uint32_t kept = 0;   // boxes for which every draw collided
  std::size_t moved_points = 0;
};

// Throws AssignError for a negative or non-finite spread or zero tries.
void validate(const ObjectNoiseConfig& config);

// For each box label in order, draws (dx, dy, dyaw) until the moved footprint overlaps no other
// box label's footprint in BEV (the others at their current place) and comes within no
// cluster's radius of its centre (copy-paste's rules), at most config.tries times. The sample
// points inside the original box (3D), except cluster points, move with it. Points are claimed
// by the first box that holds them, all before any box moves. Cluster centres are unchanged.
ObjectNoiseReport apply_object_noise(const ObjectNoiseConfig& config, labels::Rng& rng,
                                     Sample& sample);

}  // namespace mixsup::train
