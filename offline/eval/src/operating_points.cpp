#include "mixsup/eval/operating_points.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "mixsup/geometry/iou.hpp"

namespace mixsup::eval {
namespace {

bool of_class(io::ObjectType t, io::ObjectClass c) {
  switch (c) {
    case io::ObjectClass::car:
      return t == io::ObjectType::car;
    case io::ObjectClass::pedestrian:
      return t == io::ObjectType::pedestrian;
    case io::ObjectClass::cyclist:
      return t == io::ObjectType::cyclist;
  }
  return false;
}

bool neighbour_of(io::ObjectType t, io::ObjectClass c) {
  return (c == io::ObjectClass::car && t == io::ObjectType::van) ||
         (c == io::ObjectClass::pedestrian && t == io::ObjectType::person_sitting);
}

struct Target {
  geometry::Box box;
  bool valid;
  bool taken = false;
};

void count_frame(const FrameObjects& f, io::ObjectClass c, float score, float iou,
                 ClassAtScore& out) {
  std::vector<Target> targets;
  for (const io::Object& g : f.ground_truth) {
    if (of_class(g.type, c)) {
      const bool valid = g.difficulty != io::Difficulty::unknown;
      targets.push_back({g.box, valid});
      out.ground_truth += valid ? 1 : 0;
    } else if (neighbour_of(g.type, c)) {
      targets.push_back({g.box, false});
    }
  }
  std::vector<const io::Object*> dets;
  for (const io::Object& d : f.predictions) {
    if (of_class(d.type, c) && d.score >= score) {
      dets.push_back(&d);
    }
  }
  std::stable_sort(dets.begin(), dets.end(),
                   [](const io::Object* a, const io::Object* b) { return a->score > b->score; });
  for (const io::Object* d : dets) {
    Target* best = nullptr;
    float best_iou = 0.0F;
    for (Target& t : targets) {
      if (t.taken) {
        continue;
      }
      const float o = geometry::iou_bev(d->box, t.box);
      // Valid ground truth first: an ignored one wins only when no valid one overlaps enough.
      const bool better =
          best == nullptr || (t.valid && !best->valid) || (t.valid == best->valid && o > best_iou);
      if (o >= iou && better) {
        best = &t;
        best_iou = o;
      }
    }
    if (best == nullptr) {
      ++out.false_positives;
    } else {
      best->taken = true;
      ++(best->valid ? out.true_positives : out.ignored);
    }
  }
}

}  // namespace

double OperatingPoints::false_positives_per_frame(std::size_t score_index) const noexcept {
  if (frames == 0) {
    return 0.0;
  }
  std::size_t fp = 0;
  for (const auto& cls : at) {
    fp += score_index < cls.size() ? cls[score_index].false_positives : 0;
  }
  return static_cast<double>(fp) / static_cast<double>(frames);
}

OperatingPoints operating_points(std::span<const FrameObjects> frames,
                                 const OperatingPointConfig& config) {
  if (config.scores.empty()) {
    throw std::invalid_argument("operating points: no score threshold");
  }
  for (const float s : config.scores) {
    if (!(s >= 0.0F && s <= 1.0F)) {
      throw std::invalid_argument("operating points: score " + std::to_string(s) +
                                  " is outside [0, 1]");
    }
  }
  if (!(config.iou_bev > 0.0F && config.iou_bev <= 1.0F)) {
    throw std::invalid_argument("operating points: BEV IoU " + std::to_string(config.iou_bev) +
                                " is outside (0, 1]");
  }
  OperatingPoints p;
  p.config = config;
  p.frames = frames.size();
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    auto& row = p.at[static_cast<std::size_t>(c)];
    row.resize(config.scores.size());
    for (std::size_t k = 0; k < config.scores.size(); ++k) {
      for (const FrameObjects& f : frames) {
        count_frame(f, static_cast<io::ObjectClass>(c), config.scores[k], config.iou_bev, row[k]);
      }
    }
  }
  return p;
}

std::string format_operating_points(const OperatingPoints& p) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line,
                "Operating points over %zu frames (BEV IoU >= %.2f, greedy by score):\n\n"
                "| class | score >= | objects | TP | FP | recall | precision | FP / frame |\n"
                "|---|---:|---:|---:|---:|---:|---:|---:|\n",
                p.frames, static_cast<double>(p.config.iou_bev));
  out += line;
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    const std::string name(io::name(static_cast<io::ObjectClass>(c)));
    for (std::size_t k = 0; k < p.config.scores.size(); ++k) {
      const ClassAtScore& a = p.at[static_cast<std::size_t>(c)][k];
      const double per_frame =
          p.frames > 0 ? static_cast<double>(a.false_positives) / static_cast<double>(p.frames)
                       : 0.0;
      std::snprintf(line, sizeof line,
                    "| %s | %.2f | %zu | %zu | %zu | %.1f %% | %.1f %% | %.2f |\n", name.c_str(),
                    static_cast<double>(p.config.scores[k]), a.ground_truth, a.true_positives,
                    a.false_positives, 100.0 * a.recall(), 100.0 * a.precision(), per_frame);
      out += line;
    }
  }
  for (std::size_t k = 0; k < p.config.scores.size(); ++k) {
    std::snprintf(line, sizeof line, "\nAll classes, score >= %.2f: %.2f false positives per frame",
                  static_cast<double>(p.config.scores[k]), p.false_positives_per_frame(k));
    out += line;
  }
  out += "\n";
  return out;
}

}  // namespace mixsup::eval
