#pragma once
// Augmentation for a detector that must meet other sensors (issue 21): applied after the
// global transform, each drawn per sample from the caller's stream.
//  - beam subsampling (probability beam_probability): points are binned by elevation seen from
//    the sensor (bins U[min_bin_deg, max_bin_deg] wide, a random phase) and every other bin is
//    dropped: about half the rings, as a sensor with fewer beams has;
//  - intensity: scaled by U[min_intensity_scale, max_intensity_scale], a gaussian jitter of sd
//    intensity_jitter added, a share U[0, max_zero_share] set to 0, clamped to [0, 1];
//  - mount shift: points, boxes and clusters move by U[-max_mount_shift, max_mount_shift] in z,
//    so the road is no longer where the training sensor put it and the box targets follow it.
// Disabled (the default), it draws nothing: older recipes keep their samples.

#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train {

struct SensorAugmentConfig {
  bool enabled = false;
  double beam_probability = 0.3;
  double min_bin_deg = 0.3;
  double max_bin_deg = 0.9;
  double min_intensity_scale = 0.7;
  double max_intensity_scale = 1.3;
  double intensity_jitter = 0.03;
  double max_zero_share = 0.15;
  double max_mount_shift = 0.25;  // metres
};

struct SensorAugmentReport {
  bool beams_dropped = false;
  std::size_t points_dropped = 0;
  double intensity_scale = 1.0;
  double mount_shift = 0.0;
};

// Throws AssignError for a probability or share outside [0, 1], bins that are not positive and
// ordered, a non-positive or unordered scale range, or a negative jitter or shift.
void validate(const SensorAugmentConfig& config);

SensorAugmentReport apply_sensor_augment(const SensorAugmentConfig& config, labels::Rng& rng,
                                         Sample& sample);

}  // namespace mixsup::train
