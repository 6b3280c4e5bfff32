#include "mixsup/autolabel/auto_labels.hpp"

#include <algorithm>
#include <map>

#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/labels/error.hpp"
#include "mixsup/labels/truth.hpp"

namespace mixsup::autolabel {
namespace {

bool covers_box(const io::Frame& frame, const labels::ClusterLabel& c,
                std::span<const labels::BoxLabel> boxes) {
  for (const labels::BoxLabel& b : boxes) {
    std::size_t inside = 0;
    for (const std::uint32_t id : c.point_ids) {
      inside += geometry::point_in_box(frame.points[id], b.box, geometry::Region::bev) ? 1 : 0;
    }
    if (static_cast<double>(inside) >= kBoxPointShare * static_cast<double>(c.size())) {
      return true;
    }
  }
  return false;
}

// The labellable object (not boxed) this cluster is, by the match rule; nullopt for none.
std::optional<std::uint32_t> matched_object(const io::Frame& frame, const labels::FrameTruth& truth,
                                            const labels::ClusterLabel& c) {
  std::map<std::int32_t, std::size_t> inter;
  for (const std::uint32_t id : c.point_ids) {
    if (frame.instance[id] >= 0) {
      ++inter[frame.instance[id]];
    }
  }
  for (std::uint32_t o = 0; o < frame.objects.size(); ++o) {
    const io::Object& obj = frame.objects[o];
    const auto it = inter.find(obj.instance_id);
    if (obj.instance_id < 0 || it == inter.end() || io::label_class(obj.type) != c.cls) {
      continue;
    }
    const double uni = static_cast<double>(c.size() + truth.count(o) - it->second);
    if (uni > 0.0 && static_cast<double>(it->second) / uni > kMatchIou) {
      return o;
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<CleanUp> parse_clean_up(std::string_view name) noexcept {
  if (name == "none") {
    return CleanUp::none;
  }
  if (name == "false-positives") {
    return CleanUp::false_positives;
  }
  if (name == "misses") {
    return CleanUp::misses;
  }
  return std::nullopt;
}

std::string_view name(CleanUp clean_up) noexcept {
  switch (clean_up) {
    case CleanUp::none:
      return "none";
    case CleanUp::false_positives:
      return "false-positives";
    case CleanUp::misses:
      return "misses";
  }
  return "none";
}

std::vector<labels::ClusterLabel> clusters_of(const io::Frame& frame, const Segments& segments) {
  std::map<std::int32_t, std::vector<std::uint32_t>> ids;
  std::map<std::int32_t, io::ObjectClass> cls;
  for (std::size_t i = 0; i < segments.instance.size(); ++i) {
    const std::int32_t s = segments.instance[i];
    const auto type = class_of_code(segments.cls[i]);
    const auto c = type ? io::label_class(*type) : std::nullopt;
    if (s < 0 || !c) {
      continue;
    }
    ids[s].push_back(static_cast<std::uint32_t>(i));
    cls[s] = *c;
  }
  std::vector<labels::ClusterLabel> out;
  for (auto& [s, points] : ids) {
    out.push_back(labels::make_cluster(frame.points, std::move(points), cls[s], labels::kNoObject));
  }
  return out;
}

labels::LabelSet make_auto_label_set(std::span<const io::Frame> frames,
                                     std::span<const Segments> segments,
                                     const AutoLabelConfig& config, std::string dataset) {
  if (frames.size() != segments.size()) {
    throw labels::LabelError("autolabel: " + std::to_string(segments.size()) +
                             " segmentations for " + std::to_string(frames.size()) + " frames");
  }
  labels::LabelConfig human_config;
  human_config.mode =
      config.box_share > 0.0 ? labels::BudgetMode::box_share : labels::BudgetMode::all_clusters;
  human_config.share = config.box_share;
  human_config.noise = config.noise;
  human_config.seed = config.seed;
  // What `mixsup labels` would give: its boxes are kept, its clusters stand by for the misses.
  const labels::LabelSet human = labels::make_label_set(frames, human_config, dataset);
  labels::LabelSet set;
  set.dataset = std::move(dataset);
  set.config = human_config;
  set.cluster_cost = config.clean_up == CleanUp::none ? 0.0 : 0.5 * labels::kClusterCost;
  set.frames.resize(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const io::Frame& frame = frames[f];
    const labels::FrameLabels& h = human.frames[f];
    labels::FrameLabels& out = set.frames[f];
    out.frame_id = h.frame_id;
    out.num_objects = h.num_objects;
    out.skipped_empty = h.skipped_empty;
    out.boxes = h.boxes;
    if (segments[f].instance.size() != frame.points.size()) {
      throw labels::LabelError("autolabel: frame '" + frame.id + "' has " +
                               std::to_string(frame.points.size()) + " points, its segments " +
                               std::to_string(segments[f].instance.size()));
    }
    if (config.clean_up != CleanUp::none && !frame.has_point_labels()) {
      throw labels::LabelError("autolabel: the clean-up needs per-point truth, which frame '" +
                               frame.id + "' has not (simulated data has)");
    }
    std::vector<std::uint8_t> found(frame.objects.size(), 0);
    const std::optional<labels::FrameTruth> truth =
        config.clean_up != CleanUp::none ? std::optional<labels::FrameTruth>(frame) : std::nullopt;
    for (labels::ClusterLabel& c : clusters_of(frame, segments[f])) {
      if (covers_box(frame, c, out.boxes)) {
        continue;
      }
      if (truth) {
        const auto o = matched_object(frame, *truth, c);
        if (!o) {
          continue;  // a false positive: the clean-up removes it
        }
        found[*o] = 1;
      }
      out.clusters.push_back(std::move(c));
    }
    if (config.clean_up == CleanUp::misses) {
      for (const labels::ClusterLabel& c : h.clusters) {
        if (found[c.object] == 0) {
          out.clusters.push_back(c);
        }
      }
    }
  }
  return set;
}

}  // namespace mixsup::autolabel
