#include "mixsup/labels/noise.hpp"

#include <numbers>

#include "mixsup/labels/error.hpp"

namespace mixsup::labels {

std::string_view describe(ClusterNoise noise) noexcept {
  switch (noise) {
    case ClusterNoise::enlarge:
      return "noise 0: enlarge U[1.0, 1.1) per dimension";
    case ClusterNoise::shift_enlarge:
      return "noise 1: shift U[-0.1, 0.1] m, enlarge 0-50 %";
    case ClusterNoise::shift_enlarge_rotate:
      return "noise 2: shift U[-0.2, 0.2] m, enlarge 0-20 %, rotate U[-15, 15] deg";
    case ClusterNoise::clicks:
      return "noise 3: simulated three-click annotator";
  }
  return "unknown noise";
}

BoxPerturbation draw_perturbation(ClusterNoise noise, Rng& rng) {
  double max_enlarge = 0.0;
  double max_shift = 0.0;
  double max_rotation = 0.0;
  switch (noise) {
    case ClusterNoise::enlarge:
      max_enlarge = 0.1;
      break;
    case ClusterNoise::shift_enlarge:
      max_enlarge = 0.5;
      max_shift = 0.1;
      break;
    case ClusterNoise::shift_enlarge_rotate:
      max_enlarge = 0.2;
      max_shift = 0.2;
      max_rotation = 15.0 * std::numbers::pi / 180.0;
      break;
    case ClusterNoise::clicks:
      throw LabelError("the three-click noise perturbs clicks, not a box");
  }
  BoxPerturbation p;
  for (float& s : p.scale) {
    s = static_cast<float>(uniform(rng, 1.0, 1.0 + max_enlarge));
  }
  if (max_shift > 0.0) {
    for (float& s : p.shift) {
      s = static_cast<float>(uniform(rng, -max_shift, max_shift));
    }
  }
  if (max_rotation > 0.0) {
    p.rotation = static_cast<float>(uniform(rng, -max_rotation, max_rotation));
  }
  return p;
}

geometry::Box apply(const geometry::Box& box, const BoxPerturbation& p) noexcept {
  geometry::Box b = box;
  b.x += p.shift[0];
  b.y += p.shift[1];
  b.z += p.shift[2];
  b.l *= p.scale[0];
  b.w *= p.scale[1];
  b.h *= p.scale[2];
  b.yaw = geometry::normalize_yaw(b.yaw + p.rotation);
  return b;
}

std::vector<std::uint32_t> coarse_point_ids(std::span<const geometry::Point> points,
                                            const geometry::Box& truth, ClusterNoise noise,
                                            const ClickNoise& clicks, Rng& rng) {
  if (noise == ClusterNoise::clicks) {
    return points_in_parallelogram(points, simulate_clicks(truth, clicks, rng));
  }
  return point_ids_in_box(points, apply(truth, draw_perturbation(noise, rng)),
                          geometry::Region::box3d);
}

}  // namespace mixsup::labels
