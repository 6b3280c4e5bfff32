// evaluate_object.cpp's eval_class, cleanData and computeStatistics, restated on Row. Names
// of the devkit's variables are kept where they help to compare the two side by side.

#include "mixsup/eval/devkit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <strings.h>

namespace mixsup::eval::devkit {
namespace {

constexpr std::array<std::int32_t, 3> kMinHeight{40, 25, 25};
constexpr std::array<std::int32_t, 3> kMaxOcclusion{0, 1, 2};
constexpr std::array<double, 3> kMaxTruncation{0.15, 0.3, 0.5};
constexpr std::array<const char*, 3> kClassNames{"car", "pedestrian", "cyclist"};

bool same_name(const std::string& a, const char* b) noexcept {
  return strcasecmp(a.c_str(), b) == 0;
}

// The overlaps of one frame under one metric, computed once for every level and threshold.
struct FrameOverlaps {
  std::size_t num_gt = 0;
  std::vector<double> det_gt;  // [det * num_gt + gt], criterion -1
  std::vector<double> det_dc;  // [dc * num_det + det], criterion 0
};

double overlap(Metric metric, const Row& det, const Row& gt, int criterion) noexcept {
  switch (metric) {
    case Metric::image:
      return image_overlap(det, gt, criterion);
    case Metric::ground:
      return ground_overlap(det, gt, criterion);
    case Metric::box3d:
      return box3d_overlap(det, gt, criterion);
  }
  return 0.0;
}

struct Clean {
  std::vector<std::int32_t> ignored_gt;   // 0 valid, 1 ignored or neighbour, -1 other
  std::vector<std::int32_t> ignored_det;  // 0 valid, 1 too low, -1 other class
  std::vector<std::size_t> dc;            // indices of DontCare rows
  std::int32_t n_gt = 0;
};

Clean clean_data(std::size_t current_class, const FrameRows& f, std::size_t difficulty) {
  Clean c;
  const char* cls = kClassNames[current_class];
  for (const Row& g : f.ground_truth) {
    const double height = g.y2 - g.y1;
    std::int32_t valid_class = -1;
    if (same_name(g.type, cls)) {
      valid_class = 1;
    } else if (strcasecmp(cls, "Pedestrian") == 0 && same_name(g.type, "Person_sitting")) {
      valid_class = 0;
    } else if (strcasecmp(cls, "Car") == 0 && same_name(g.type, "Van")) {
      valid_class = 0;
    }
    const bool ignore = g.occlusion > kMaxOcclusion[difficulty] ||
                        g.truncation > kMaxTruncation[difficulty] ||
                        height <= kMinHeight[difficulty];
    if (valid_class == 1 && !ignore) {
      c.ignored_gt.push_back(0);
      ++c.n_gt;
    } else if (valid_class == 0 || (ignore && valid_class == 1)) {
      c.ignored_gt.push_back(1);
    } else {
      c.ignored_gt.push_back(-1);
    }
  }
  for (std::size_t i = 0; i < f.ground_truth.size(); ++i) {
    if (same_name(f.ground_truth[i].type, "DontCare")) {
      c.dc.push_back(i);
    }
  }
  for (const Row& d : f.detections) {
    const bool valid_class = same_name(d.type, cls);
    const auto height = static_cast<std::int32_t>(std::fabs(d.y1 - d.y2));
    if (height < kMinHeight[difficulty]) {
      c.ignored_det.push_back(1);
    } else {
      c.ignored_det.push_back(valid_class ? 0 : -1);
    }
  }
  return c;
}

struct PrData {
  std::vector<double> v;
  double similarity = 0.0;
  std::int32_t tp = 0, fp = 0, fn = 0;
};

PrData compute_statistics(const FrameRows& f, const FrameOverlaps& o, const Clean& c,
                          bool compute_fp, double min_overlap, bool compute_aos, double thresh) {
  PrData stat;
  constexpr double kNoDetection = -10000000;
  const std::size_t nd = f.detections.size();
  std::vector<double> delta;
  std::vector<bool> assigned_detection(nd, false);
  std::vector<bool> ignored_threshold(nd, false);
  if (compute_fp) {
    for (std::size_t j = 0; j < nd; ++j) {
      ignored_threshold[j] = f.detections[j].score < thresh;
    }
  }
  for (std::size_t i = 0; i < f.ground_truth.size(); ++i) {
    if (c.ignored_gt[i] == -1) {
      continue;
    }
    std::size_t det_idx = 0;
    double valid_detection = kNoDetection;
    double max_overlap = 0;
    bool assigned_ignored_det = false;
    for (std::size_t j = 0; j < nd; ++j) {
      if (c.ignored_det[j] == -1 || assigned_detection[j] || ignored_threshold[j]) {
        continue;
      }
      const double ov = o.det_gt[j * o.num_gt + i];
      const double score = f.detections[j].score;
      if (!compute_fp && ov > min_overlap && score > valid_detection) {
        det_idx = j;
        valid_detection = score;
      } else if (compute_fp && ov > min_overlap && (ov > max_overlap || assigned_ignored_det) &&
                 c.ignored_det[j] == 0) {
        max_overlap = ov;
        det_idx = j;
        valid_detection = 1;
        assigned_ignored_det = false;
      } else if (compute_fp && ov > min_overlap && valid_detection == kNoDetection &&
                 c.ignored_det[j] == 1) {
        det_idx = j;
        valid_detection = 1;
        assigned_ignored_det = true;
      }
    }
    if (valid_detection == kNoDetection && c.ignored_gt[i] == 0) {
      ++stat.fn;
    } else if (valid_detection != kNoDetection &&
               (c.ignored_gt[i] == 1 || c.ignored_det[det_idx] == 1)) {
      assigned_detection[det_idx] = true;
    } else if (valid_detection != kNoDetection) {
      ++stat.tp;
      stat.v.push_back(f.detections[det_idx].score);
      if (compute_aos) {
        delta.push_back(f.ground_truth[i].alpha - f.detections[det_idx].alpha);
      }
      assigned_detection[det_idx] = true;
    }
  }
  if (!compute_fp) {
    return stat;
  }
  for (std::size_t j = 0; j < nd; ++j) {
    if (!(assigned_detection[j] || c.ignored_det[j] == -1 || c.ignored_det[j] == 1 ||
          ignored_threshold[j])) {
      ++stat.fp;
    }
  }
  std::int32_t nstuff = 0;
  for (std::size_t k = 0; k < c.dc.size(); ++k) {
    for (std::size_t j = 0; j < nd; ++j) {
      if (assigned_detection[j] || c.ignored_det[j] == -1 || c.ignored_det[j] == 1 ||
          ignored_threshold[j]) {
        continue;
      }
      if (o.det_dc[k * nd + j] > min_overlap) {
        assigned_detection[j] = true;
        ++nstuff;
      }
    }
  }
  stat.fp -= nstuff;
  if (compute_aos) {
    double sum = 0.0;  // false positives add similarity 0
    for (const double d : delta) {
      sum += (1.0 + std::cos(d)) / 2.0;
    }
    stat.similarity = (stat.tp > 0 || stat.fp > 0) ? sum : -1;
  }
  return stat;
}

// precision[i] = *max_element(precision.begin() + i, precision.end()), NaN and all.
void envelope(PrecisionSamples& p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = *std::max_element(p.begin() + static_cast<std::ptrdiff_t>(i), p.end());
  }
}

LevelResult eval_class(std::size_t current_class, std::span<const FrameRows> frames,
                       std::span<const FrameOverlaps> overlaps, bool compute_aos,
                       double min_overlap, std::size_t difficulty) {
  LevelResult out;
  std::int32_t n_gt = 0;
  std::vector<double> v;
  std::vector<Clean> cleaned;
  cleaned.reserve(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    cleaned.push_back(clean_data(current_class, frames[i], difficulty));
    n_gt += cleaned.back().n_gt;
    const PrData pr =
        compute_statistics(frames[i], overlaps[i], cleaned.back(), false, min_overlap, false, 0);
    v.insert(v.end(), pr.v.begin(), pr.v.end());
  }
  out.num_gt = static_cast<std::size_t>(n_gt);
  out.thresholds = recall_thresholds(v, out.num_gt);
  const std::size_t nt = out.thresholds.size();
  std::vector<PrData> pr(nt);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    for (std::size_t t = 0; t < nt; ++t) {
      const PrData tmp = compute_statistics(frames[i], overlaps[i], cleaned[i], true, min_overlap,
                                            compute_aos, out.thresholds[t]);
      pr[t].tp += tmp.tp;
      pr[t].fp += tmp.fp;
      pr[t].fn += tmp.fn;
      if (tmp.similarity != -1) {
        pr[t].similarity += tmp.similarity;
      }
    }
  }
  for (std::size_t t = 0; t < nt; ++t) {
    const double denom = static_cast<double>(pr[t].tp + pr[t].fp);
    out.precision[t] = pr[t].tp / denom;
    if (compute_aos) {
      out.aos[t] = pr[t].similarity / denom;
    }
  }
  envelope(out.precision, nt);
  out.ap_r40 = average_precision(out.precision, Interpolation::r40);
  out.ap_r11 = average_precision(out.precision, Interpolation::r11);
  if (compute_aos) {
    envelope(out.aos, nt);
    out.aos_r40 = average_precision(out.aos, Interpolation::r40);
    out.aos_r11 = average_precision(out.aos, Interpolation::r11);
  }
  return out;
}

FrameOverlaps frame_overlaps(const FrameRows& f, Metric metric, bool dc_2d) {
  FrameOverlaps o;
  const std::size_t ng = f.ground_truth.size();
  const std::size_t nd = f.detections.size();
  o.num_gt = ng;
  o.det_gt.resize(nd * ng);
  for (std::size_t j = 0; j < nd; ++j) {
    for (std::size_t i = 0; i < ng; ++i) {
      o.det_gt[j * ng + i] = overlap(metric, f.detections[j], f.ground_truth[i], -1);
    }
  }
  std::vector<std::size_t> dc;
  for (std::size_t i = 0; i < ng; ++i) {
    if (same_name(f.ground_truth[i].type, "DontCare")) {
      dc.push_back(i);
    }
  }
  o.det_dc.resize(dc.size() * nd);
  const Metric dc_metric = dc_2d ? Metric::image : metric;
  for (std::size_t k = 0; k < dc.size(); ++k) {
    for (std::size_t j = 0; j < nd; ++j) {
      o.det_dc[k * nd + j] = overlap(dc_metric, f.detections[j], f.ground_truth[dc[k]], 0);
    }
  }
  return o;
}

}  // namespace

std::string_view name(Metric metric) noexcept {
  switch (metric) {
    case Metric::image:
      return "2D";
    case Metric::ground:
      return "BEV";
    case Metric::box3d:
      return "3D";
  }
  return "?";
}

Options Options::loose() noexcept {
  Options o;
  o.min_overlap[1] = {0.5, 0.25, 0.25};
  o.min_overlap[2] = {0.5, 0.25, 0.25};
  return o;
}

const ClassResult& Result::of(io::ObjectClass cls) const {
  for (const ClassResult& c : classes) {
    if (c.cls == cls) {
      return c;
    }
  }
  throw std::out_of_range("devkit::Result::of: class not evaluated");
}

namespace {
std::optional<double> mean_of(const Result& r, Metric metric, std::size_t level,
                              Interpolation interpolation, bool aos) {
  double sum = 0.0;
  int n = 0;
  for (const ClassResult& c : r.classes) {
    const MetricResult& m = c.of(metric);
    const LevelResult& l = m.levels.at(level);
    if (l.num_gt == 0) {
      continue;
    }
    ++n;
    if (m.evaluated && (!aos || m.has_aos)) {
      const bool r40 = interpolation == Interpolation::r40;
      sum += aos ? (r40 ? l.aos_r40 : l.aos_r11) : (r40 ? l.ap_r40 : l.ap_r11);
    }
  }
  if (n == 0) {
    return std::nullopt;
  }
  return sum / n;
}
}  // namespace

std::optional<double> Result::mean_ap(Metric metric, std::size_t level,
                                      Interpolation interpolation) const {
  return mean_of(*this, metric, level, interpolation, false);
}

std::optional<double> Result::mean_aos(std::size_t level, Interpolation interpolation) const {
  if (!compute_aos) {
    return std::nullopt;
  }
  return mean_of(*this, Metric::image, level, interpolation, true);
}

Result evaluate(std::span<const FrameRows> frames, const Options& options) {
  Result r;
  r.options = options;
  r.num_frames = frames.size();
  // loadDetections: AOS only if no detection has alpha = -10; a class and metric only if
  // some detection of the class provides that box.
  bool compute_aos = true;
  std::array<std::array<bool, 3>, kNumMetrics> eval{};
  for (const FrameRows& f : frames) {
    r.num_detections += f.detections.size();
    for (const Row& d : f.detections) {
      if (d.alpha == -10) {
        compute_aos = false;
      }
      for (std::size_t c = 0; c < 3; ++c) {
        if (!same_name(d.type, kClassNames[c])) {
          continue;
        }
        eval[0][c] = eval[0][c] || d.x1 >= 0;
        eval[1][c] = eval[1][c] || (d.t1 != -1000 && d.t3 != -1000 && d.w > 0 && d.l > 0);
        eval[2][c] = eval[2][c] || (d.t1 != -1000 && d.t2 != -1000 && d.t3 != -1000 && d.h > 0 &&
                                    d.w > 0 && d.l > 0);
        break;
      }
    }
  }
  r.compute_aos = compute_aos && r.num_detections > 0;
  std::array<std::vector<FrameOverlaps>, kNumMetrics> overlaps;
  for (int m = 0; m < kNumMetrics; ++m) {
    for (const FrameRows& f : frames) {
      overlaps[static_cast<std::size_t>(m)].push_back(
          frame_overlaps(f, static_cast<Metric>(m), m != 0 && options.dont_care_2d_in_3d));
    }
  }
  for (std::size_t c = 0; c < 3; ++c) {
    ClassResult cr;
    cr.cls = static_cast<io::ObjectClass>(c);
    for (std::size_t m = 0; m < kNumMetrics; ++m) {
      MetricResult& mr = cr.metrics[m];
      mr.evaluated = eval[m][c];
      // AOS is computed on the 2-D metric only ("don't evaluate AOS for birdview boxes").
      mr.has_aos = mr.evaluated && m == 0 && compute_aos;
      for (std::size_t level = 0; level < 3; ++level) {
        if (mr.evaluated) {
          mr.levels[level] =
              eval_class(c, frames, overlaps[m], mr.has_aos, options.min_overlap[m][c], level);
        } else {
          // Not evaluated, as in the devkit; the count of ground truth still tells the user
          // what was missed.
          std::int32_t n = 0;
          for (const FrameRows& f : frames) {
            n += clean_data(c, f, level).n_gt;
          }
          mr.levels[level].num_gt = static_cast<std::size_t>(n);
        }
      }
    }
    r.classes.push_back(std::move(cr));
  }
  return r;
}

}  // namespace mixsup::eval::devkit
