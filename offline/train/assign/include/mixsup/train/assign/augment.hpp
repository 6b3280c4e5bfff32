#pragma once
// Training augmentation: copy-paste (gt_database.hpp), per-object noise when enabled
// (object_noise.hpp), then CenterPoint's global flip, rotation and scaling of the whole sample.
// Every draw comes from the caller's labels::Rng (std::mt19937_64 with our own uniform mapping), so
// a seed gives the same sample everywhere.

#include <numbers>

#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/gt_database.hpp"
#include "mixsup/train/assign/object_noise.hpp"
#include "mixsup/train/assign/sample.hpp"
#include "mixsup/train/assign/sensor_augment.hpp"

namespace mixsup::train {

struct GlobalAugmentConfig {
  double flip_probability = 0.5;                 // y -> -y (yaw -> -yaw)
  double max_rotation = std::numbers::pi / 4.0;  // about +z, U[-max, max]
  double min_scale = 0.95;                       // U[min, max)
  double max_scale = 1.05;
};

struct GlobalTransform {
  bool flip = false;
  double rotation = 0.0;
  double scale = 1.0;
};

// Throws AssignError for a probability outside [0, 1], a negative rotation or a scale range
// that is not positive and ordered.
void validate(const GlobalAugmentConfig& config);

// Draws flip, then rotation, then scale (three draws, always, so the stream does not depend
// on the outcome).
[[nodiscard]] GlobalTransform draw_global_transform(const GlobalAugmentConfig& config,
                                                    labels::Rng& rng);

// Applies flip, then rotation, then scaling to points, boxes (centre, size, yaw wrapped to
// (-pi, pi]) and clusters. A cluster with point ids gets its centre and radius recomputed from
// its moved points (the midpoint of the extents is what the label means); one without is moved
// as a point, its radius scaled as (radius - 0.25) * scale + 0.25.
void apply_global_transform(const GlobalTransform& transform, Sample& sample);

struct AugmentConfig {
  bool copy_paste = true;
  PasteConfig paste{};
  ObjectNoiseConfig object_noise{};
  GlobalAugmentConfig global{};
  SensorAugmentConfig sensor{};  // off by default (sensor_augment.hpp)
};

struct AugmentReport {
  PasteReport paste{};
  ObjectNoiseReport object_noise{};
  GlobalTransform transform{};
  SensorAugmentReport sensor{};
};

// Copy-paste (when enabled and database is not null), object noise (when enabled; pasted
// boxes are box labels by then, so they move too), the global transform, then the sensor
// augmentation (when enabled).
AugmentReport augment(const AugmentConfig& config, const GtDatabase* database, labels::Rng& rng,
                      Sample& sample);

}  // namespace mixsup::train
