#pragma once
// The kitti appearance (README "Appearance"): intensity as the real KITTI frames show it.

#include "mixsup/io/frame.hpp"

namespace mixsup::sim::detail {

// reflectivity: the material's; incidence: |cos| of the angle to the surface normal; range in
// metres; u_zero uniform in [0, 1) and jitter standard normal, both drawn for every ray.
// Returns a multiple of 0.01 in [0, 0.99], as KITTI's files hold.
[[nodiscard]] float kitti_intensity(float reflectivity, float incidence, float range,
                                    io::PointClass cls, double u_zero, double jitter) noexcept;

}  // namespace mixsup::sim::detail
