#include "mixsup/detectors/config.hpp"

#include <cmath>

namespace mixsup::detectors {
namespace {

// Cells along an extent; the extent must be a whole number of pillars (checked by validate).
int cells(float min, float max, float pillar) noexcept {
  return static_cast<int>(std::lround(static_cast<double>(max - min) / pillar));
}

bool whole_cells(float min, float max, float pillar) noexcept {
  const double n = static_cast<double>(max - min) / pillar;
  return std::abs(n - std::round(n)) < 1e-4;
}

}  // namespace

std::string_view architecture_name(Architecture a) noexcept {
  return a == Architecture::anchor_pillar ? kAnchorPillar : kCenterPointPillar;
}

std::string_view model_name(const Config& config) noexcept {
  if (!config.refine.enabled) {
    return architecture_name(config.architecture);
  }
  return config.architecture == Architecture::anchor_pillar ? kAnchorTwoStage
                                                            : kCenterPointTwoStage;
}

int PillarGrid::width() const noexcept {
  return cells(x_min, x_max, pillar);
}
int PillarGrid::height() const noexcept {
  return cells(y_min, y_max, pillar);
}

int Config::head_width() const noexcept {
  return grid.width() / head_stride();
}
int Config::head_height() const noexcept {
  return grid.height() / head_stride();
}

std::string_view validate(const Config& config) noexcept {
  if (config.architecture != Architecture::centerpoint_pillar &&
      config.architecture != Architecture::anchor_pillar) {
    return "architecture: expected centerpoint-pillar or anchor-pillar";
  }
  const PillarGrid& g = config.grid;
  for (float v : {g.x_min, g.x_max, g.y_min, g.y_max, g.z_min, g.z_max, g.pillar}) {
    if (!std::isfinite(v)) {
      return "grid: every bound and the pillar size must be finite";
    }
  }
  if (!(g.pillar > 0.0F)) {
    return "grid: pillar must be > 0";
  }
  if (!std::isfinite(config.sensor.mount_height) || config.sensor.mount_height < 0.0F ||
      config.sensor.mount_height > 10.0F) {
    return "sensor: mount_height must lie in [0, 10] m";
  }
  if (!(g.x_max > g.x_min) || !(g.y_max > g.y_min) || !(g.z_max > g.z_min)) {
    return "grid: each max must exceed its min";
  }
  if (!whole_cells(g.x_min, g.x_max, g.pillar) || !whole_cells(g.y_min, g.y_max, g.pillar)) {
    return "grid: x and y extents must be whole numbers of pillars";
  }
  // Three stride-2 blocks: the canvas must halve three times.
  if (g.width() % 8 != 0 || g.height() % 8 != 0 || g.width() > 4096 || g.height() > 4096) {
    return "grid: the canvas (extent / pillar) must be a multiple of 8 cells, at most 4096";
  }
  const Capacity& c = config.capacity;
  if (c.max_points < 1 || c.max_pillars < 1) {
    return "capacity: max_points and max_pillars must be >= 1";
  }
  if (c.max_points > 10'000'000 || c.max_pillars > 1'000'000) {
    return "capacity: max_points <= 10,000,000 and max_pillars <= 1,000,000";
  }
  const Backbone& b = config.backbone;
  bool widths_ok = b.pfn_channels >= 1 && b.up_channels >= 1 && b.head_channels >= 1;
  for (int i = 0; i < 3; ++i) {
    widths_ok = widths_ok && b.channels[static_cast<std::size_t>(i)] >= 1 &&
                b.convs[static_cast<std::size_t>(i)] >= 0;
  }
  widths_ok = widths_ok && b.box_head_channels >= 0 && b.box_head_channels <= 1024;
  widths_ok = widths_ok && (b.direction_bins == 0 || b.direction_bins == 2);
  // SECOND's residual yaw is only known up to its sign; the anchor head always has bins.
  if (config.architecture == Architecture::anchor_pillar && b.direction_bins != 2) {
    return "backbone: anchor-pillar needs direction_bins 2";
  }
  if (!widths_ok || b.pfn_channels > 1024 || b.head_channels > 1024) {
    return "backbone: channel counts must be in [1, 1024] and conv counts >= 0";
  }
  if (!(b.bn_momentum > 0.0F && b.bn_momentum <= 1.0F)) {
    return "backbone: bn_momentum must be in (0, 1]";
  }
  const Decode& d = config.decode;
  if (!(d.score_threshold > 0.0F && d.score_threshold < 1.0F)) {
    return "decode: score_threshold must be in (0, 1)";
  }
  if (d.pre_max < 1 || d.post_max < 1 || d.post_max > d.pre_max || d.pre_max > 100'000) {
    return "decode: need 1 <= post_max <= pre_max <= 100000";
  }
  if (!(d.nms_iou >= 0.0F && d.nms_iou <= 1.0F)) {
    return "decode: nms_iou must be in [0, 1]";
  }
  for (float r : d.circle_radius) {
    if (!(r >= 0.0F) || !std::isfinite(r)) {
      return "decode: circle radii must be finite and >= 0";
    }
  }
  for (const BoxSize& size : d.size_prior) {
    for (float v : size) {
      if (!(v >= 0.01F && v <= 100.0F)) {  // also refuses NaN
        return "decode: size_prior entries must be in [0.01, 100] m";
      }
    }
  }
  const Refine& r = config.refine;
  if (r.enabled &&
      (r.proposals < 1 || r.proposals > d.post_max || r.grid < 1 || r.grid > 16 ||
       r.max_points < 1 || r.max_points > 1024 || r.point_channels < 1 || r.point_channels > 1024 ||
       r.hidden < 1 || r.hidden > 4096 || !(r.region_scale >= 1.0F && r.region_scale <= 3.0F))) {
    return "refine: need 1 <= proposals <= decode.post_max, grid in [1, 16], max_points in "
           "[1, 1024], widths in [1, 1024] (hidden 4096) and region_scale in [1, 3]";
  }
  // The second stage finds each proposal's points by their x and y in the pillar rows.
  if (r.enabled && !config.point_features.absolute_xy) {
    return "refine: the second stage needs point_features.absolute_xy (it reads the points' x "
           "and y from the pillar rows)";
  }
  return {};
}

}  // namespace mixsup::detectors
