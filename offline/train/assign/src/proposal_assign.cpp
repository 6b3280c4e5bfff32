#include "mixsup/train/assign/proposal_assign.hpp"

#include <algorithm>
#include <cmath>

#include "mixsup/geometry/iou.hpp"
#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/error.hpp"

namespace mixsup::train {
namespace {

bool unit(float v) noexcept {
  return v >= 0.0F && v <= 1.0F;
}

// A cluster can share points with the box only if some point lies within the box's BEV
// half-diagonal of its centre and within the cluster's radius of the cluster centre.
bool may_touch(const geometry::Box& box, const SampleCluster& c) noexcept {
  const float dx = box.x - c.centre.x;
  const float dy = box.y - c.centre.y;
  const float reach = 0.5F * std::hypot(box.l, box.w) + c.radius;
  return dx * dx + dy * dy <= reach * reach;
}

std::size_t points_inside(std::span<const geometry::Point> points,
                          const geometry::Box& region) noexcept {
  std::size_t inside = 0;
  for (const geometry::Point& p : points) {
    inside += geometry::point_in_box(p, region, geometry::Region::box3d) ? 1U : 0U;
  }
  return inside;
}

// The box-cluster IoU given |P(R)| (`inside`), so a proposal counts its points once for all
// clusters.
float cluster_iou(std::span<const geometry::Point> points, const geometry::Box& region,
                  std::span<const std::uint32_t> cluster, std::size_t inside) noexcept {
  std::size_t both = 0;
  for (const std::uint32_t id : cluster) {
    both +=
        id < points.size() && geometry::point_in_box(points[id], region, geometry::Region::box3d)
            ? 1U
            : 0U;
  }
  const std::size_t uni = inside + cluster.size() - both;
  return uni == 0 ? 0.0F : static_cast<float>(static_cast<double>(both) / static_cast<double>(uni));
}

}  // namespace

void validate(const ProposalAssignConfig& c) {
  if (!unit(c.regression_iou) || !unit(c.soft_low) || !unit(c.soft_high) ||
      !(c.soft_low < c.soft_high) || c.samples < 1 || !unit(c.positive_share)) {
    throw AssignError(
        "proposal assignment: need IoU thresholds in [0, 1], soft_low < soft_high, samples >= 1 "
        "and positive_share in [0, 1]");
  }
}

float box_cluster_iou_3d(std::span<const geometry::Point> points, const geometry::Box& region,
                         std::span<const std::uint32_t> cluster) noexcept {
  return cluster_iou(points, region, cluster, points_inside(points, region));
}

float soft_target(float iou, float low, float high) noexcept {
  if (!(iou > low)) {
    return 0.0F;
  }
  if (iou >= high) {
    return 1.0F;
  }
  return (iou - low) / (high - low);
}

std::vector<ProposalTarget> assign_proposals(const Sample& sample,
                                             std::span<const detectors::Detection> proposals,
                                             const ProposalAssignConfig& config) {
  validate(config);
  std::vector<ProposalTarget> out(proposals.size());
  for (std::size_t i = 0; i < proposals.size(); ++i) {
    const detectors::Detection& p = proposals[i];
    ProposalTarget& t = out[i];
    for (std::size_t b = 0; b < sample.boxes.size(); ++b) {
      const SampleBox& box = sample.boxes[b];
      if (static_cast<std::int32_t>(box.cls) != p.cls) {
        continue;
      }
      const float iou = geometry::iou_3d(p.box, box.box);
      if (iou > t.box_iou) {
        t.box_iou = iou;
        t.box = static_cast<std::int32_t>(b);
      }
    }
    // |P(R)| once per proposal, then each nearby cluster's share of it.
    std::size_t inside = 0;
    bool counted = false;
    for (const SampleCluster& c : sample.clusters) {
      if (static_cast<std::int32_t>(c.cls) != p.cls || c.point_ids.empty() ||
          !may_touch(p.box, c)) {
        continue;
      }
      if (!counted) {
        inside = points_inside(sample.points, p.box);
        counted = true;
      }
      const float iou = cluster_iou(sample.points, p.box, c.point_ids, inside);
      t.cluster_iou = std::max(t.cluster_iou, iou);
    }
    t.iou = std::max(t.box_iou, t.cluster_iou);
    if (t.iou > 0.0F) {
      t.match = t.box_iou >= t.cluster_iou ? ProposalMatch::box : ProposalMatch::cluster;
    }
    t.score = soft_target(t.iou, config.soft_low, config.soft_high);
    t.regress = t.box >= 0 && t.box_iou > config.regression_iou;
    if (t.regress) {
      t.residuals =
          detectors::encode_residuals(p.box, sample.boxes[static_cast<std::size_t>(t.box)].box);
    }
  }
  return out;
}

std::vector<std::uint32_t> sample_proposals(std::span<const ProposalTarget> targets,
                                            const ProposalAssignConfig& config,
                                            std::uint64_t seed) {
  validate(config);
  std::vector<std::uint32_t> fg;
  std::vector<std::uint32_t> bg;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    (targets[i].iou >= config.regression_iou ? fg : bg).push_back(static_cast<std::uint32_t>(i));
  }
  labels::Rng rng(seed);
  for (std::vector<std::uint32_t>* group : {&fg, &bg}) {  // Fisher-Yates
    for (std::size_t i = group->size(); i > 1; --i) {
      std::swap((*group)[i - 1], (*group)[labels::uniform_index(rng, i)]);
    }
  }
  const auto total = static_cast<std::size_t>(config.samples);
  const std::size_t want_fg = std::min(
      fg.size(),
      static_cast<std::size_t>(std::lround(config.positive_share * static_cast<float>(total))));
  const std::size_t take_bg = std::min(bg.size(), total - want_fg);
  const std::size_t take_fg = std::min(fg.size(), total - take_bg);
  std::vector<std::uint32_t> picked(fg.begin(), fg.begin() + static_cast<std::ptrdiff_t>(take_fg));
  picked.insert(picked.end(), bg.begin(), bg.begin() + static_cast<std::ptrdiff_t>(take_bg));
  std::sort(picked.begin(), picked.end());
  return picked;
}

}  // namespace mixsup::train
