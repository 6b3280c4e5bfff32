#include "mixsup/train/assign/augment.hpp"

#include <cmath>
#include <string>

#include "mixsup/geometry/box.hpp"
#include "mixsup/labels/cluster.hpp"
#include "mixsup/train/assign/error.hpp"

namespace mixsup::train {

void validate(const GlobalAugmentConfig& c) {
  if (!(c.flip_probability >= 0.0 && c.flip_probability <= 1.0)) {
    throw AssignError("augment: flip_probability must lie in [0, 1], got " +
                      std::to_string(c.flip_probability));
  }
  if (!(c.max_rotation >= 0.0) || !std::isfinite(c.max_rotation)) {
    throw AssignError("augment: max_rotation must be finite and >= 0, got " +
                      std::to_string(c.max_rotation));
  }
  if (!(c.min_scale > 0.0 && c.min_scale <= c.max_scale) || !std::isfinite(c.max_scale)) {
    throw AssignError("augment: need 0 < min_scale <= max_scale, got " +
                      std::to_string(c.min_scale) + ", " + std::to_string(c.max_scale));
  }
}

GlobalTransform draw_global_transform(const GlobalAugmentConfig& config, labels::Rng& rng) {
  validate(config);
  GlobalTransform t;
  t.flip = labels::uniform01(rng) < config.flip_probability;
  t.rotation = labels::uniform(rng, -config.max_rotation, config.max_rotation);
  t.scale = labels::uniform(rng, config.min_scale, config.max_scale);
  return t;
}

void apply_global_transform(const GlobalTransform& t, Sample& sample) {
  const double c = std::cos(t.rotation);
  const double s = std::sin(t.rotation);
  const double k = t.scale;
  const double fy = t.flip ? -1.0 : 1.0;
  // One affine map in double: flip, rotate, scale.
  const auto move = [&](float& x, float& y, float& z) {
    const double x0 = x;
    const double y0 = fy * y;
    x = static_cast<float>(k * (c * x0 - s * y0));
    y = static_cast<float>(k * (s * x0 + c * y0));
    z = static_cast<float>(k * z);
  };
  for (geometry::Point& p : sample.points) {
    move(p.x, p.y, p.z);
  }
  for (SampleBox& b : sample.boxes) {
    move(b.box.x, b.box.y, b.box.z);
    b.box.l = static_cast<float>(k * b.box.l);
    b.box.w = static_cast<float>(k * b.box.w);
    b.box.h = static_cast<float>(k * b.box.h);
    const double yaw = fy * static_cast<double>(b.box.yaw) + t.rotation;
    b.box.yaw = geometry::normalize_yaw(static_cast<float>(yaw));
  }
  for (SampleCluster& cl : sample.clusters) {
    if (cl.point_ids.empty()) {
      move(cl.centre.x, cl.centre.y, cl.centre.z);
      const double margin = labels::kClusterRadiusMargin;
      cl.radius = static_cast<float>((cl.radius - margin) * k + margin);
    }
  }
  refresh_cluster_centres(sample);
}

AugmentReport augment(const AugmentConfig& config, const GtDatabase* database, labels::Rng& rng,
                      Sample& sample) {
  AugmentReport r;
  if (config.copy_paste && database != nullptr) {
    r.paste = copy_paste(*database, config.paste, rng, sample);
  }
  if (config.object_noise.enabled) {
    r.object_noise = apply_object_noise(config.object_noise, rng, sample);
  }
  r.transform = draw_global_transform(config.global, rng);
  apply_global_transform(r.transform, sample);
  r.sensor = apply_sensor_augment(config.sensor, rng, sample);
  return r;
}

}  // namespace mixsup::train
