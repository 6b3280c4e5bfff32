#include "appearance.hpp"

#include <algorithm>
#include <cmath>

namespace mixsup::sim::detail {
namespace {

// Per group: a gain on the material's reflectivity, how little incidence matters (flat 1: not
// at all, 0: Lambertian), the share of returns that read exactly 0 near (<= 12 m) and far
// (>= 37 m), linear between, the relative spread (sd) of a return around its mean, and how much
// dimmer it gets per metre beyond 10 m. Fitted by hand to `mixsup stats --intensity` of the real
// frames; the README has both tables.
struct Look {
  float gain;
  float flat;
  float zero_near;
  float zero_far;
  float spread;
  float falloff;
};

Look look_of(io::PointClass cls) noexcept {
  switch (cls) {
    case io::PointClass::ground:
    case io::PointClass::road:
    case io::PointClass::sidewalk:
      return {1.0F, 0.9F, 0.02F, 0.5F, 0.3F, 0.012F};
    case io::PointClass::car:
      // Most returns from car paint read 0 in KITTI (a glossy surface sends the pulse away).
      return {1.15F, 0.5F, 0.7F, 0.8F, 0.15F, 0.0F};
    case io::PointClass::pedestrian:
      return {1.25F, 0.8F, 0.03F, 0.1F, 0.15F, 0.0F};
    case io::PointClass::cyclist:
      return {1.0F, 0.5F, 0.3F, 0.45F, 0.15F, 0.0F};
    default:  // walls, fences, vegetation, poles, clutter
      return {0.9F, 0.7F, 0.08F, 0.25F, 0.15F, 0.0F};
  }
}

// Retro-reflectors (plates, signs, tail lights) answer at any angle and never read 0.
constexpr float kRetroReflective = 0.8F;

}  // namespace

float kitti_intensity(float reflectivity, float incidence, float range, io::PointClass cls,
                      double u_zero, double jitter) noexcept {
  const Look k = look_of(cls);
  if (reflectivity < kRetroReflective) {
    const float ramp = std::clamp((range - 12.0F) / 25.0F, 0.0F, 1.0F);
    const float zero = k.zero_near + (k.zero_far - k.zero_near) * ramp;
    if (u_zero < static_cast<double>(zero)) {
      return 0.0F;
    }
  }
  const float shade = k.flat + (1.0F - k.flat) * incidence;
  const float dim = std::max(0.2F, 1.0F - k.falloff * std::max(range - 10.0F, 0.0F));
  const float v =
      k.gain * reflectivity * shade * dim * (1.0F + k.spread * static_cast<float>(jitter));
  return std::clamp(std::floor(v * 100.0F), 0.0F, 99.0F) / 100.0F;
}

}  // namespace mixsup::sim::detail
