#pragma once
// Simulated coarse labels (docs/method.md section 2): perturb the true box, take the points inside.
// noise 0: enlarge each dimension by an independent factor from U[1.0, 1.1), centre and yaw kept
//          (the authors' training setting);
// noise 1: shift the centre by U[-0.1, 0.1] m per axis, enlarge each dimension U[1.0, 1.5);
// noise 2: shift U[-0.2, 0.2] m per axis, enlarge U[1.0, 1.2), rotate U[-15, 15] degrees;
// clicks:  the simulated three-click annotator of three_click.hpp (BEV parallelogram, any height).
// Points of the ground or of other objects inside the perturbed region belong to the cluster,
// as they would in a real coarse label.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "mixsup/geometry/box.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/labels/cluster.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/labels/three_click.hpp"

namespace mixsup::labels {

enum class ClusterNoise : std::uint8_t {
  enlarge = 0,               // noise 0
  shift_enlarge = 1,         // noise 1
  shift_enlarge_rotate = 2,  // noise 2
  clicks = 3,                // simulated three-click annotator
};
[[nodiscard]] std::string_view describe(ClusterNoise noise) noexcept;

struct BoxPerturbation {
  std::array<float, 3> scale{1.0F, 1.0F, 1.0F};  // l, w, h factors
  std::array<float, 3> shift{};                  // x, y, z, metres
  float rotation = 0.0F;                         // radians added to yaw
};

// One draw for noise 0, 1 or 2 (in this order: scale l, w, h; shift x, y, z; rotation).
// Throws LabelError for ClusterNoise::clicks, which perturbs clicks, not a box.
[[nodiscard]] BoxPerturbation draw_perturbation(ClusterNoise noise, Rng& rng);
[[nodiscard]] geometry::Box apply(const geometry::Box& box, const BoxPerturbation& p) noexcept;

// The point ids of one simulated coarse label of `truth` (possibly empty).
[[nodiscard]] std::vector<std::uint32_t> coarse_point_ids(std::span<const geometry::Point> points,
                                                          const geometry::Box& truth,
                                                          ClusterNoise noise,
                                                          const ClickNoise& clicks, Rng& rng);

}  // namespace mixsup::labels
