#include "mixsup/labels/pseudo_boxes.hpp"

#include <algorithm>
#include <string>

#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/labels/error.hpp"

namespace mixsup::labels {

void validate(const PseudoBoxConfig& config) {
  if (!(config.min_score > 0.0F && config.min_score <= 1.0F)) {
    throw LabelError("self-training: min score must be in (0, 1], got " +
                     std::to_string(config.min_score));
  }
  if (!(config.min_point_share > 0.0F && config.min_point_share <= 1.0F)) {
    throw LabelError("self-training: min point share must be in (0, 1], got " +
                     std::to_string(config.min_point_share));
  }
}

PseudoBoxReport& PseudoBoxReport::operator+=(const PseudoBoxReport& other) noexcept {
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    clusters[k] += other.clusters[k];
    replaced[k] += other.replaced[k];
  }
  confident += other.confident;
  unmatched += other.unmatched;
  return *this;
}

PseudoBoxReport replace_clusters(FrameLabels& labels, std::span<const geometry::Point> points,
                                 std::span<const io::Object> predictions,
                                 const PseudoBoxConfig& config) {
  validate(config);
  PseudoBoxReport report;
  for (const ClusterLabel& c : labels.clusters) {
    ++report.clusters[static_cast<std::size_t>(c.cls)];
  }
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < predictions.size(); ++i) {
    if (io::label_class(predictions[i].type).has_value() &&
        predictions[i].score >= config.min_score) {
      order.push_back(i);
    }
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return predictions[a].score > predictions[b].score;
  });
  report.confident = order.size();

  std::vector<std::uint8_t> taken(labels.clusters.size(), 0);
  for (const std::size_t i : order) {
    const io::Object& p = predictions[i];
    const io::ObjectClass cls = *io::label_class(p.type);
    std::size_t best = labels.clusters.size();
    double best_share = 0.0;
    for (std::size_t c = 0; c < labels.clusters.size(); ++c) {
      const ClusterLabel& cluster = labels.clusters[c];
      if (taken[c] != 0 || cluster.cls != cls || cluster.point_ids.empty()) {
        continue;
      }
      std::size_t inside = 0;
      for (const std::uint32_t id : cluster.point_ids) {
        if (id >= points.size()) {
          throw LabelError("frame '" + labels.frame_id + "': cluster of object " +
                           std::to_string(cluster.object) + " names point " + std::to_string(id) +
                           " of " + std::to_string(points.size()));
        }
        inside += geometry::point_in_box(points[id], p.box, geometry::Region::bev) ? 1U : 0U;
      }
      const double share =
          static_cast<double>(inside) / static_cast<double>(cluster.point_ids.size());
      if (share > best_share) {
        best_share = share;
        best = c;
      }
    }
    if (best == labels.clusters.size() || best_share < config.min_point_share) {
      ++report.unmatched;
      continue;
    }
    taken[best] = 1;
    const ClusterLabel& cluster = labels.clusters[best];
    labels.boxes.push_back({cluster.object, cluster.cls, p.box, p.score});
    ++report.replaced[static_cast<std::size_t>(cls)];
  }
  std::vector<ClusterLabel> kept;
  kept.reserve(labels.clusters.size());
  for (std::size_t c = 0; c < labels.clusters.size(); ++c) {
    if (taken[c] == 0) {
      kept.push_back(std::move(labels.clusters[c]));
    }
  }
  labels.clusters = std::move(kept);
  return report;
}

LabelSet with_pseudo_boxes(const LabelSet& set, std::span<const io::Frame> frames,
                           std::span<const std::vector<io::Object>> predictions,
                           const PseudoBoxConfig& config, PseudoBoxReport* report) {
  validate(config);
  check_fits(frames, set);
  if (predictions.size() != frames.size()) {
    throw LabelError("self-training: predictions for " + std::to_string(predictions.size()) +
                     " frames, data set of " + std::to_string(frames.size()));
  }
  LabelSet out = set;
  PseudoBoxReport total;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    total += replace_clusters(out.frames[f], frames[f].points, predictions[f], config);
  }
  if (report != nullptr) {
    *report = total;
  }
  return out;
}

}  // namespace mixsup::labels
