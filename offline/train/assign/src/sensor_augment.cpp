#include "mixsup/train/assign/sensor_augment.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "mixsup/train/assign/error.hpp"

namespace mixsup::train {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) {
    throw AssignError("sensor augment: " + what);
  }
}

// Drops the points of every other elevation bin and renumbers the clusters' point ids.
std::size_t drop_alternate_rings(double bin_deg, double phase, Sample& sample) {
  const std::size_t n = sample.points.size();
  std::vector<std::int64_t> new_index(n, -1);
  std::vector<geometry::Point> kept;
  kept.reserve(n);
  const double bin = bin_deg * std::numbers::pi / 180.0;
  for (std::size_t i = 0; i < n; ++i) {
    const geometry::Point& p = sample.points[i];
    const double elevation = std::atan2(
        static_cast<double>(p.z), std::hypot(static_cast<double>(p.x), static_cast<double>(p.y)));
    const auto ring = static_cast<std::int64_t>(std::floor(elevation / bin + phase));
    if ((ring & 1) == 0) {
      new_index[i] = static_cast<std::int64_t>(kept.size());
      kept.push_back(p);
    }
  }
  const std::size_t dropped = n - kept.size();
  sample.points = std::move(kept);
  for (SampleCluster& c : sample.clusters) {
    if (c.point_ids.empty()) {
      continue;
    }
    std::vector<std::uint32_t> ids;
    for (const std::uint32_t id : c.point_ids) {
      if (new_index[id] >= 0) {
        ids.push_back(static_cast<std::uint32_t>(new_index[id]));
      }
    }
    // A cluster whose points all went keeps its centre and radius (known by them alone).
    c.point_ids = std::move(ids);
  }
  return dropped;
}

}  // namespace

void validate(const SensorAugmentConfig& c) {
  require(c.beam_probability >= 0.0 && c.beam_probability <= 1.0,
          "beam_probability must lie in [0, 1]");
  require(c.min_bin_deg > 0.0 && c.min_bin_deg <= c.max_bin_deg && std::isfinite(c.max_bin_deg),
          "need 0 < min_bin_deg <= max_bin_deg");
  require(c.min_intensity_scale > 0.0 && c.min_intensity_scale <= c.max_intensity_scale &&
              std::isfinite(c.max_intensity_scale),
          "need 0 < min_intensity_scale <= max_intensity_scale");
  require(c.intensity_jitter >= 0.0 && std::isfinite(c.intensity_jitter),
          "intensity_jitter must be finite and >= 0");
  require(c.max_zero_share >= 0.0 && c.max_zero_share <= 1.0, "max_zero_share must lie in [0, 1]");
  require(c.max_mount_shift >= 0.0 && std::isfinite(c.max_mount_shift),
          "max_mount_shift must be finite and >= 0");
}

SensorAugmentReport apply_sensor_augment(const SensorAugmentConfig& config, labels::Rng& rng,
                                         Sample& sample) {
  SensorAugmentReport r;
  if (!config.enabled) {
    return r;
  }
  validate(config);
  // Every draw is made whatever the outcome, so the stream does not depend on it.
  r.beams_dropped = labels::uniform01(rng) < config.beam_probability;
  const double bin = labels::uniform(rng, config.min_bin_deg, config.max_bin_deg);
  const double phase = labels::uniform01(rng);
  r.intensity_scale = labels::uniform(rng, config.min_intensity_scale, config.max_intensity_scale);
  const double zero_share = labels::uniform(rng, 0.0, config.max_zero_share);
  r.mount_shift = labels::uniform(rng, -config.max_mount_shift, config.max_mount_shift);

  if (r.beams_dropped) {
    r.points_dropped = drop_alternate_rings(bin, phase, sample);
  }
  const auto shift = static_cast<float>(r.mount_shift);
  for (geometry::Point& p : sample.points) {
    const double jitter = config.intensity_jitter * labels::standard_normal(rng);
    const bool zero = labels::uniform01(rng) < zero_share;
    const double v = zero ? 0.0 : r.intensity_scale * static_cast<double>(p.intensity) + jitter;
    p.intensity = static_cast<float>(std::clamp(v, 0.0, 1.0));
    p.z += shift;
  }
  for (SampleBox& b : sample.boxes) {
    b.box.z += shift;
  }
  for (SampleCluster& c : sample.clusters) {
    if (c.point_ids.empty()) {
      c.centre.z += shift;
    }
  }
  refresh_cluster_centres(sample);
  return r;
}

}  // namespace mixsup::train
