#include "mixsup/eval/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/iou.hpp"
#include "mixsup/kitti/difficulty.hpp"

namespace mixsup::eval {
namespace {

// The devkit's minimum 2-D box height per level (evaluate_object.cpp, MIN_HEIGHT).
constexpr std::array<double, kLevels.size()> kMinHeight{40.0, 25.0, 25.0};

// The devkit's three states of ignored_gt / ignored_det.
enum class Role : std::int8_t { none = -1, valid = 0, ignored = 1 };

struct Match {
  std::size_t det;
  double iou;
};

// One frame's objects as one class sees them, with the overlaps that do not depend on the
// level: computed once, then read by the 2 x 3 x (1 + 41) passes.
struct FrameView {
  std::vector<bool> gt_is_class;         // false: the neighbouring class
  std::vector<io::Difficulty> gt_level;  // the easiest level the object meets
  std::vector<bool> det_is_class;        // false: another class (min-height rule only)
  std::vector<double> det_score;
  std::vector<double> det_height;  // of the 2-D box
  std::vector<double> gt_yaw;
  std::vector<double> det_yaw;
  // [metric][gt]: the detections overlapping the object above the class's threshold, by index.
  std::array<std::vector<std::vector<Match>>, kNumMetrics> matches;
  std::vector<double> dont_care_overlap;  // [dc * num_det + det], criterion "det area"
  std::size_t num_dont_care = 0;

  [[nodiscard]] std::size_t num_gt() const noexcept { return gt_is_class.size(); }
  [[nodiscard]] std::size_t num_det() const noexcept { return det_is_class.size(); }
};

std::optional<io::ObjectClass> neighbour_of(io::ObjectType type) noexcept {
  switch (type) {
    case io::ObjectType::van:
      return io::ObjectClass::car;
    case io::ObjectType::person_sitting:
      return io::ObjectClass::pedestrian;
    default:
      return std::nullopt;
  }
}

// Whether the BEV footprints' circumscribed circles meet.
bool may_overlap(const geometry::Box& a, const geometry::Box& b) noexcept {
  const double dx = static_cast<double>(a.x) - b.x;
  const double dy = static_cast<double>(a.y) - b.y;
  const double r = 0.5 * (std::hypot(static_cast<double>(a.l), static_cast<double>(a.w)) +
                          std::hypot(static_cast<double>(b.l), static_cast<double>(b.w)));
  return dx * dx + dy * dy <= r * r;
}

// imageBoxOverlap(det, dc, 0): the share of the detection's 2-D box inside the region.
double image_overlap_of_first(const std::array<float, 4>& a, const std::array<float, 4>& b) {
  const double w = std::min<double>(a[2], b[2]) - std::max<double>(a[0], b[0]);
  const double h = std::min<double>(a[3], b[3]) - std::max<double>(a[1], b[1]);
  if (w <= 0.0 || h <= 0.0) {
    return 0.0;
  }
  const double area = (static_cast<double>(a[2]) - a[0]) * (static_cast<double>(a[3]) - a[1]);
  return w * h / area;
}

FrameView make_view(const FrameObjects& frame, io::ObjectClass cls, const EvalConfig& config) {
  FrameView v;
  std::vector<const io::Object*> gt;
  std::vector<const io::Object*> det;
  std::vector<const io::Object*> dont_care;
  for (const io::Object& o : frame.ground_truth) {
    if (o.type == io::ObjectType::dont_care) {
      dont_care.push_back(&o);
      continue;
    }
    const bool is_class = io::label_class(o.type) == cls;
    if (!is_class && neighbour_of(o.type) != cls) {
      continue;
    }
    gt.push_back(&o);
    v.gt_yaw.push_back(static_cast<double>(o.box.yaw));
    v.gt_is_class.push_back(is_class);
    v.gt_level.push_back(config.difficulty == DifficultySource::given ? o.difficulty
                                                                      : kitti::kitti_difficulty(o));
  }
  for (const io::Object& o : frame.predictions) {
    const std::optional<io::ObjectClass> c = io::label_class(o.type);
    if (!c || (*c != cls && !config.detection_min_height)) {
      continue;
    }
    det.push_back(&o);
    v.det_is_class.push_back(*c == cls);
    v.det_score.push_back(static_cast<double>(o.score));
    v.det_yaw.push_back(static_cast<double>(o.box.yaw));
    v.det_height.push_back(std::fabs(static_cast<double>(o.bbox2d[3]) - o.bbox2d[1]));
  }
  for (int m = 0; m < kNumMetrics; ++m) {
    const auto metric = static_cast<Metric>(m);
    const double min_iou = config.iou.at(metric, cls);
    auto& matches = v.matches[static_cast<std::size_t>(m)];
    matches.resize(gt.size());
    for (std::size_t i = 0; i < gt.size(); ++i) {
      for (std::size_t j = 0; j < det.size(); ++j) {
        if (!may_overlap(det[j]->box, gt[i]->box)) {
          continue;  // most pairs of a frame: 0, without the polygon clipping
        }
        const auto iou = static_cast<double>(metric == Metric::box3d
                                                 ? geometry::iou_3d(det[j]->box, gt[i]->box)
                                                 : geometry::iou_bev(det[j]->box, gt[i]->box));
        if (iou > min_iou) {
          matches[i].push_back({j, iou});
        }
      }
    }
  }
  if (config.dont_care == DontCareRule::image_box) {
    v.num_dont_care = dont_care.size();
    v.dont_care_overlap.resize(dont_care.size() * det.size());
    for (std::size_t k = 0; k < dont_care.size(); ++k) {
      for (std::size_t j = 0; j < det.size(); ++j) {
        v.dont_care_overlap[k * det.size() + j] =
            image_overlap_of_first(det[j]->bbox2d, dont_care[k]->bbox2d);
      }
    }
  }
  return v;
}

// cleanData for one frame, class and level.
struct Roles {
  std::vector<Role> gt;
  std::vector<Role> det;
  std::size_t num_valid_gt = 0;
  std::size_t num_ignored_gt = 0;
};

Roles assign_roles(const FrameView& v, std::size_t level, const EvalConfig& config) {
  Roles r;
  r.gt.resize(v.num_gt());
  for (std::size_t i = 0; i < v.num_gt(); ++i) {
    const bool meets = static_cast<std::size_t>(v.gt_level[i]) <= level;
    if (v.gt_is_class[i] && meets) {
      r.gt[i] = Role::valid;
      ++r.num_valid_gt;
    } else {
      r.gt[i] = Role::ignored;
      ++r.num_ignored_gt;
    }
  }
  r.det.resize(v.num_det());
  for (std::size_t j = 0; j < v.num_det(); ++j) {
    if (config.detection_min_height && v.det_height[j] < kMinHeight[level]) {
      r.det[j] = Role::ignored;
    } else {
      r.det[j] = v.det_is_class[j] ? Role::valid : Role::none;
    }
  }
  return r;
}

// computeStatistics with compute_fp = false: the scores of the true positives, each ground
// truth object taking the overlapping detection of highest score.
void collect_tp_scores(const FrameView& v, const Roles& r,
                       const std::vector<std::vector<Match>>& matches,
                       std::vector<double>& scores) {
  const std::size_t nd = v.num_det();
  std::vector<bool> assigned(nd, false);
  for (std::size_t i = 0; i < v.num_gt(); ++i) {
    bool found = false;
    std::size_t best = 0;
    for (const Match& m : matches[i]) {
      const std::size_t j = m.det;
      if (r.det[j] == Role::none || assigned[j]) {
        continue;
      }
      if (!found || v.det_score[j] > v.det_score[best]) {
        found = true;
        best = j;
      }
    }
    if (!found) {
      continue;
    }
    assigned[best] = true;
    if (r.gt[i] == Role::valid && r.det[best] == Role::valid) {
      scores.push_back(v.det_score[best]);
    }
  }
}

// computeStatistics with compute_fp = true at one score threshold.
Counts count_at(const FrameView& v, const Roles& r, const std::vector<std::vector<Match>>& matches,
                double min_iou, double threshold, double& similarity) {
  Counts c;
  const std::size_t nd = v.num_det();
  std::vector<bool> assigned(nd, false);
  for (std::size_t i = 0; i < v.num_gt(); ++i) {
    bool found = false;
    bool found_ignored = false;
    std::size_t idx = 0;
    double max_iou = 0.0;
    for (const Match& m : matches[i]) {
      const std::size_t j = m.det;
      if (r.det[j] == Role::none || assigned[j] || v.det_score[j] < threshold) {
        continue;
      }
      const double overlap = m.iou;
      // The greatest overlap among valid detections; an ignored one only while nothing else
      // matched, and any valid one displaces it.
      if (r.det[j] == Role::valid && (overlap > max_iou || found_ignored)) {
        max_iou = overlap;
        idx = j;
        found = true;
        found_ignored = false;
      } else if (r.det[j] == Role::ignored && !found) {
        idx = j;
        found = true;
        found_ignored = true;
      }
    }
    if (!found) {
      c.fn += r.gt[i] == Role::valid ? 1 : 0;
    } else {
      assigned[idx] = true;
      if (r.gt[i] == Role::valid && r.det[idx] == Role::valid) {
        ++c.tp;
        similarity += (1.0 + std::cos(v.gt_yaw[i] - v.det_yaw[idx])) / 2.0;
      }
    }
  }
  std::size_t fp = 0;
  for (std::size_t j = 0; j < nd; ++j) {
    if (!assigned[j] && r.det[j] == Role::valid && v.det_score[j] >= threshold) {
      ++fp;
    }
  }
  std::size_t in_dont_care = 0;
  for (std::size_t k = 0; k < v.num_dont_care; ++k) {
    for (std::size_t j = 0; j < nd; ++j) {
      if (assigned[j] || r.det[j] != Role::valid || v.det_score[j] < threshold) {
        continue;
      }
      if (v.dont_care_overlap[k * nd + j] > min_iou) {
        assigned[j] = true;
        ++in_dont_care;
      }
    }
  }
  c.fp = fp - in_dont_care;
  return c;
}

Curve make_curve(const std::vector<FrameView>& views, const std::vector<Roles>& roles,
                 Metric metric, double min_iou) {
  Curve curve;
  const auto m = static_cast<std::size_t>(metric);
  std::vector<double> scores;
  for (std::size_t f = 0; f < views.size(); ++f) {
    curve.num_gt += roles[f].num_valid_gt;
    curve.num_ignored_gt += roles[f].num_ignored_gt;
    collect_tp_scores(views[f], roles[f], views[f].matches[m], scores);
  }
  curve.thresholds = recall_thresholds(std::move(scores), curve.num_gt);
  curve.counts.resize(curve.thresholds.size());
  std::vector<double> similarity(curve.thresholds.size(), 0.0);
  for (std::size_t f = 0; f < views.size(); ++f) {
    for (std::size_t t = 0; t < curve.thresholds.size(); ++t) {
      const Counts c = count_at(views[f], roles[f], views[f].matches[m], min_iou,
                                curve.thresholds[t], similarity[t]);
      curve.counts[t].tp += c.tp;
      curve.counts[t].fp += c.fp;
      curve.counts[t].fn += c.fn;
    }
  }
  std::vector<double> raw;
  std::vector<double> raw_aos;
  for (std::size_t t = 0; t < curve.counts.size(); ++t) {
    const Counts& c = curve.counts[t];
    const auto tp = static_cast<double>(c.tp);
    const auto detected = static_cast<double>(c.tp + c.fp);
    curve.recall.push_back(c.tp + c.fn > 0 ? tp / static_cast<double>(c.tp + c.fn) : 0.0);
    raw.push_back(detected > 0 ? tp / detected : 0.0);
    raw_aos.push_back(detected > 0 ? similarity[t] / detected : 0.0);
  }
  curve.precision = interpolate_precision(raw);
  curve.ap_r40 = average_precision(curve.precision, Interpolation::r40);
  curve.ap_r11 = average_precision(curve.precision, Interpolation::r11);
  curve.aos = interpolate_precision(raw_aos);
  curve.aos_r40 = average_precision(curve.aos, Interpolation::r40);
  curve.aos_r11 = average_precision(curve.aos, Interpolation::r11);
  return curve;
}

void check_objects(std::span<const FrameObjects> frames) {
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const auto check = [f](const io::Object& o, std::size_t k, const char* what) {
      const geometry::BoxError e = geometry::check_box(o.box);
      if (e != geometry::BoxError::none) {
        throw std::invalid_argument("frame " + std::to_string(f) + ", " + what + " " +
                                    std::to_string(k) + " (" + std::string(io::kitti_name(o.type)) +
                                    "): " + std::string(geometry::describe(e)));
      }
    };
    for (std::size_t k = 0; k < frames[f].ground_truth.size(); ++k) {
      const io::Object& o = frames[f].ground_truth[k];
      if (o.type != io::ObjectType::dont_care) {
        check(o, k, "ground truth object");
      }
    }
    for (std::size_t k = 0; k < frames[f].predictions.size(); ++k) {
      const io::Object& o = frames[f].predictions[k];
      if (!io::label_class(o.type)) {
        continue;
      }
      check(o, k, "prediction");
      if (!std::isfinite(o.score)) {
        throw std::invalid_argument("frame " + std::to_string(f) + ", prediction " +
                                    std::to_string(k) + ": score is not finite");
      }
    }
  }
}

}  // namespace

const Curve& ClassResult::curve(Metric metric, io::Difficulty level) const {
  const auto l = static_cast<std::size_t>(level);
  if (l >= kLevels.size()) {
    throw std::invalid_argument("no curve for difficulty " + std::string(io::name(level)));
  }
  return curves[static_cast<std::size_t>(metric)][l];
}

const ClassResult& EvalResult::of(io::ObjectClass cls) const {
  for (const ClassResult& c : classes) {
    if (c.cls == cls) {
      return c;
    }
  }
  throw std::invalid_argument("no result for class " + std::string(io::name(cls)));
}

std::optional<double> EvalResult::mean_ap(Metric metric, io::Difficulty level,
                                          Interpolation interpolation) const {
  double sum = 0.0;
  int n = 0;
  for (const ClassResult& c : classes) {
    const Curve& curve = c.curve(metric, level);
    if (curve.defined()) {
      sum += curve.ap(interpolation);
      ++n;
    }
  }
  if (n == 0) {
    return std::nullopt;
  }
  return sum / n;
}

EvalResult evaluate(std::span<const FrameObjects> frames, const EvalConfig& config) {
  check_objects(frames);
  EvalResult result;
  result.config = config;
  result.num_frames = frames.size();
  for (const FrameObjects& f : frames) {
    result.num_predictions += static_cast<std::size_t>(
        std::count_if(f.predictions.begin(), f.predictions.end(),
                      [](const io::Object& o) { return io::label_class(o.type).has_value(); }));
  }
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    const auto cls = static_cast<io::ObjectClass>(c);
    std::vector<FrameView> views;
    views.reserve(frames.size());
    for (const FrameObjects& f : frames) {
      views.push_back(make_view(f, cls, config));
    }
    ClassResult cr;
    cr.cls = cls;
    for (std::size_t level = 0; level < kLevels.size(); ++level) {
      std::vector<Roles> roles;
      roles.reserve(views.size());
      for (const FrameView& v : views) {
        roles.push_back(assign_roles(v, level, config));
      }
      for (int m = 0; m < kNumMetrics; ++m) {
        const auto metric = static_cast<Metric>(m);
        cr.curves[static_cast<std::size_t>(m)][level] =
            make_curve(views, roles, metric, config.iou.at(metric, cls));
      }
    }
    result.classes.push_back(std::move(cr));
  }
  return result;
}

EvalResult evaluate(std::span<const io::Frame> ground_truth,
                    std::span<const std::vector<io::Object>> predictions,
                    const EvalConfig& config) {
  if (ground_truth.size() != predictions.size()) {
    throw std::invalid_argument("evaluate: " + std::to_string(ground_truth.size()) +
                                " ground truth frames but predictions for " +
                                std::to_string(predictions.size()));
  }
  std::vector<FrameObjects> frames;
  frames.reserve(ground_truth.size());
  for (std::size_t i = 0; i < ground_truth.size(); ++i) {
    frames.push_back({ground_truth[i].objects, predictions[i]});
  }
  return evaluate(frames, config);
}

EvalResult evaluate(std::span<const std::vector<io::Object>> ground_truth,
                    std::span<const std::vector<io::Object>> predictions,
                    const EvalConfig& config) {
  if (ground_truth.size() != predictions.size()) {
    throw std::invalid_argument("evaluate: " + std::to_string(ground_truth.size()) +
                                " ground truth frames but predictions for " +
                                std::to_string(predictions.size()));
  }
  std::vector<FrameObjects> frames;
  frames.reserve(ground_truth.size());
  for (std::size_t i = 0; i < ground_truth.size(); ++i) {
    frames.push_back({ground_truth[i], predictions[i]});
  }
  return evaluate(frames, config);
}

}  // namespace mixsup::eval
