#include "mixsup/labels/label_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "mixsup/labels/budget.hpp"
#include "mixsup/labels/error.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/labels/truth.hpp"

namespace mixsup::labels {
namespace {

constexpr std::array<std::pair<BudgetMode, std::string_view>, 4> kModeNames{{
    {BudgetMode::box_share, "box_share"},
    {BudgetMode::frame_share, "frame_share"},
    {BudgetMode::all_boxes, "all_boxes"},
    {BudgetMode::all_clusters, "all_clusters"},
}};

std::uint64_t cluster_stream_index(std::uint32_t frame, std::uint32_t object) noexcept {
  return (static_cast<std::uint64_t>(frame) << 32U) | object;
}

std::string frame_name(std::size_t f, const std::string& id) {
  return "frame " + std::to_string(f) + " ('" + id + "')";
}

}  // namespace

std::string_view name(BudgetMode mode) noexcept {
  for (const auto& [m, n] : kModeNames) {
    if (m == mode) {
      return n;
    }
  }
  return "unknown";
}

std::optional<BudgetMode> parse_budget_mode(std::string_view text) noexcept {
  for (const auto& [m, n] : kModeNames) {
    if (n == text) {
      return m;
    }
  }
  return std::nullopt;
}

void validate(const LabelConfig& config) {
  if (name(config.mode) == "unknown") {
    throw LabelError("label config: unknown budget mode " +
                     std::to_string(static_cast<int>(config.mode)));
  }
  if (!(config.share >= 0.0 && config.share <= 1.0)) {
    throw LabelError("label config: share must be in [0, 1], got " + std::to_string(config.share));
  }
  for (std::size_t c = 0; c < config.boost.size(); ++c) {
    const auto& b = config.boost[c];
    if (!b) {
      continue;
    }
    const std::string cls(io::name(static_cast<io::ObjectClass>(c)));
    if (config.mode != BudgetMode::box_share) {
      throw LabelError("label config: a boost (" + cls + ") applies to box_share only, not " +
                       std::string(name(config.mode)));
    }
    if (!(*b >= 0.0 && *b <= 1.0)) {
      throw LabelError("label config: boost of " + cls + " must be in [0, 1], got " +
                       std::to_string(*b));
    }
  }
  if (static_cast<int>(config.noise) > static_cast<int>(ClusterNoise::clicks)) {
    throw LabelError("label config: noise must be 0, 1, 2 or 3, got " +
                     std::to_string(static_cast<int>(config.noise)));
  }
  if (!std::isfinite(config.clicks.margin)) {
    throw LabelError("label config: click margin must be finite");
  }
  if (!(config.clicks.sigma >= 0.0F && std::isfinite(config.clicks.sigma))) {
    throw LabelError("label config: click sigma must be finite and >= 0, got " +
                     std::to_string(config.clicks.sigma));
  }
}

std::size_t LabelSet::num_boxes() const noexcept {
  std::size_t n = 0;
  for (const auto& f : frames) {
    n += f.boxes.size();
  }
  return n;
}

std::size_t LabelSet::num_pseudo_boxes() const noexcept {
  std::size_t n = 0;
  for (const auto& f : frames) {
    n += static_cast<std::size_t>(std::count_if(f.boxes.begin(), f.boxes.end(),
                                                [](const BoxLabel& b) { return b.is_pseudo(); }));
  }
  return n;
}

std::size_t LabelSet::num_clusters() const noexcept {
  std::size_t n = 0;
  for (const auto& f : frames) {
    n += f.clusters.size();
  }
  return n;
}

std::size_t LabelSet::num_objects() const noexcept {
  std::size_t n = 0;
  for (const auto& f : frames) {
    n += f.num_objects;
  }
  return n;
}

LabelSet make_label_set(std::span<const io::Frame> frames, const LabelConfig& config,
                        std::string dataset) {
  validate(config);
  if (frames.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw LabelError("make_label_set: too many frames");
  }
  LabelSet set;
  set.dataset = std::move(dataset);
  set.config = config;
  set.frames.resize(frames.size());

  std::vector<ObjectRef> objects;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const io::Frame& frame = frames[f];
    const FrameTruth truth(frame);
    const auto refs = labellable_objects(frame, truth, static_cast<std::uint32_t>(f));
    const auto label_class_objects = static_cast<std::size_t>(
        std::count_if(frame.objects.begin(), frame.objects.end(),
                      [](const io::Object& o) { return io::label_class(o.type).has_value(); }));
    FrameLabels& out = set.frames[f];
    out.frame_id = frame.id;
    out.num_objects = static_cast<std::uint32_t>(refs.size());
    out.skipped_empty = static_cast<std::uint32_t>(label_class_objects - refs.size());
    objects.insert(objects.end(), refs.begin(), refs.end());
  }

  std::vector<std::uint8_t> boxed(objects.size(), 0);
  switch (config.mode) {
    case BudgetMode::box_share:
      boxed = select_box_objects(objects, config.share, config.boost, config.seed);
      break;
    case BudgetMode::frame_share: {
      const auto chosen = select_frames(frames.size(), config.share, config.seed);
      for (std::size_t i = 0; i < objects.size(); ++i) {
        boxed[i] = chosen[objects[i].frame];
      }
      break;
    }
    case BudgetMode::all_boxes:
      std::fill(boxed.begin(), boxed.end(), std::uint8_t{1});
      break;
    case BudgetMode::all_clusters:
      break;
  }
  const bool rest_are_clusters =
      config.mode == BudgetMode::box_share || config.mode == BudgetMode::all_clusters;

  for (std::size_t i = 0; i < objects.size(); ++i) {
    const ObjectRef& ref = objects[i];
    const io::Frame& frame = frames[ref.frame];
    const io::Object& obj = frame.objects[ref.object];
    FrameLabels& out = set.frames[ref.frame];
    if (boxed[i] != 0) {
      out.boxes.push_back({ref.object, ref.cls, obj.box});
    } else if (rest_are_clusters) {
      Rng rng = make_rng(config.seed, Stream::cluster, cluster_stream_index(ref.frame, ref.object));
      auto ids = coarse_point_ids(frame.points, obj.box, config.noise, config.clicks, rng);
      if (ids.empty()) {
        out.dropped_clusters.push_back(ref.object);
      } else {
        out.clusters.push_back(make_cluster(frame.points, std::move(ids), ref.cls, ref.object));
      }
    }
  }
  return set;
}

double annotation_cost(std::size_t num_boxes, std::size_t num_clusters, std::size_t num_objects,
                       double cluster_cost) {
  if (num_objects == 0) {
    return 0.0;
  }
  return (static_cast<double>(num_boxes) + cluster_cost * static_cast<double>(num_clusters)) /
         static_cast<double>(num_objects);
}

double annotation_cost(const LabelSet& set) {
  const std::size_t pseudo = set.num_pseudo_boxes();
  return annotation_cost(set.num_boxes() - pseudo, set.num_clusters() + pseudo, set.num_objects(),
                         set.cluster_cost);
}

void check_fits(std::span<const io::Frame> frames, const LabelSet& set) {
  if (frames.size() != set.frames.size()) {
    throw LabelError("label set has " + std::to_string(set.frames.size()) + " frames, data set " +
                     std::to_string(frames.size()));
  }
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const io::Frame& frame = frames[f];
    const FrameLabels& labels = set.frames[f];
    const std::string where = frame_name(f, frame.id);
    if (labels.frame_id != frame.id) {
      throw LabelError(where + ": label set names it '" + labels.frame_id + "'");
    }
    std::vector<std::uint8_t> used(frame.objects.size(), 0);
    const auto check_object = [&](std::uint32_t object, std::optional<io::ObjectClass> cls) {
      if (object >= frame.objects.size()) {
        throw LabelError(where + ": label of object " + std::to_string(object) + ", frame has " +
                         std::to_string(frame.objects.size()));
      }
      if (used[object] != 0) {
        throw LabelError(where + ": object " + std::to_string(object) + " is labelled twice");
      }
      used[object] = 1;
      const auto truth_cls = io::label_class(frame.objects[object].type);
      if (!truth_cls || (cls && *cls != *truth_cls)) {
        throw LabelError(where + ": object " + std::to_string(object) + " is a " +
                         std::string(io::kitti_name(frame.objects[object].type)) +
                         ", labelled otherwise");
      }
    };
    for (const auto& b : labels.boxes) {
      if (b.object != kNoObject) {
        check_object(b.object, b.cls);
      }
    }
    for (const auto& c : labels.clusters) {
      if (c.object != kNoObject) {
        check_object(c.object, c.cls);
      }
      for (const std::uint32_t id : c.point_ids) {
        if (id >= frame.points.size()) {
          throw LabelError(where + ": cluster of object " + std::to_string(c.object) +
                           " names point " + std::to_string(id) + " of " +
                           std::to_string(frame.points.size()));
        }
      }
    }
    for (const std::uint32_t o : labels.dropped_clusters) {
      check_object(o, std::nullopt);
    }
  }
}

NoiseReport noise_miou(std::span<const io::Frame> frames, const LabelSet& set) {
  check_fits(frames, set);
  NoiseReport r;
  double sum = 0.0;
  std::array<double, io::kNumObjectClasses> class_sum{};
  r.min_iou = 1.0;
  const auto add = [&](io::ObjectClass cls, double iou) {
    ++r.clusters;
    sum += iou;
    r.min_iou = std::min(r.min_iou, iou);
    const auto c = static_cast<std::size_t>(cls);
    ++r.class_clusters[c];
    class_sum[c] += iou;
  };
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const FrameTruth truth(frames[f]);
    for (const auto& c : set.frames[f].clusters) {
      if (c.object == kNoObject) {
        continue;
      }
      std::size_t inter = 0;
      for (const std::uint32_t id : c.point_ids) {
        inter += static_cast<std::size_t>(truth.contains(c.object, id));
      }
      const std::size_t uni = c.size() + truth.count(c.object) - inter;
      add(c.cls, uni == 0 ? 0.0 : static_cast<double>(inter) / static_cast<double>(uni));
    }
    for (const std::uint32_t o : set.frames[f].dropped_clusters) {
      add(*io::label_class(frames[f].objects[o].type), 0.0);
      ++r.dropped;
    }
  }
  if (r.clusters == 0) {
    r.min_iou = 0.0;
    return r;
  }
  r.mean_iou = sum / static_cast<double>(r.clusters);
  for (std::size_t c = 0; c < class_sum.size(); ++c) {
    if (r.class_clusters[c] > 0) {
      r.class_mean_iou[c] = class_sum[c] / static_cast<double>(r.class_clusters[c]);
    }
  }
  return r;
}

}  // namespace mixsup::labels
