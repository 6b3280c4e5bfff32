#include "mixsup/eval/panoptic.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <tuple>

namespace mixsup::eval {
namespace {

std::vector<PanopticSegment> restricted(std::span<const PanopticSegment> segments,
                                        std::span<const std::uint8_t> scored) {
  std::vector<PanopticSegment> out;
  for (const PanopticSegment& s : segments) {
    PanopticSegment r{s.cls, {}};
    for (const std::uint32_t id : s.points) {
      if (scored[id] != 0) {  // span::operator[] does not check: done by the caller's size test
        r.points.push_back(id);
      }
    }
    if (!r.points.empty()) {
      out.push_back(std::move(r));
    }
  }
  return out;
}

void check_ids(std::span<const PanopticSegment> segments, std::size_t n) {
  for (const PanopticSegment& s : segments) {
    for (const std::uint32_t id : s.points) {
      if (id >= n) {
        throw std::out_of_range("panoptic quality: point id " + std::to_string(id) + " of " +
                                std::to_string(n) + " points");
      }
    }
  }
}

double mean_of(const PanopticReport& r, double (PanopticCounts::*f)() const noexcept) {
  double sum = 0.0;
  int n = 0;
  for (const PanopticCounts& c : r.classes) {
    if (!c.empty()) {
      sum += (c.*f)();
      ++n;
    }
  }
  return n == 0 ? 0.0 : sum / n;
}

}  // namespace

double PanopticCounts::sq() const noexcept {
  return tp == 0 ? 0.0 : iou_sum / static_cast<double>(tp);
}

double PanopticCounts::rq() const noexcept {
  const double d = static_cast<double>(tp) + 0.5 * static_cast<double>(fp + fn);
  return d == 0.0 ? 0.0 : static_cast<double>(tp) / d;
}

double PanopticReport::pq() const noexcept {
  return mean_of(*this, &PanopticCounts::pq);
}
double PanopticReport::sq() const noexcept {
  return mean_of(*this, &PanopticCounts::sq);
}
double PanopticReport::rq() const noexcept {
  return mean_of(*this, &PanopticCounts::rq);
}

void add_frame(PanopticReport& report, std::span<const PanopticSegment> predicted,
               std::span<const PanopticSegment> truth, std::span<const std::uint8_t> scored) {
  check_ids(predicted, scored.size());
  check_ids(truth, scored.size());
  const std::vector<PanopticSegment> pred = restricted(predicted, scored);
  const std::vector<PanopticSegment> gt = restricted(truth, scored);
  // Which true segments hold each point (they may overlap).
  std::multimap<std::uint32_t, std::size_t> owner;
  for (std::size_t g = 0; g < gt.size(); ++g) {
    for (const std::uint32_t id : gt[g].points) {
      owner.emplace(id, g);
    }
  }
  std::vector<std::tuple<double, std::size_t, std::size_t>> candidates;  // (-IoU, pred, truth)
  for (std::size_t p = 0; p < pred.size(); ++p) {
    std::map<std::size_t, std::size_t> inter;
    for (const std::uint32_t id : pred[p].points) {
      const auto [lo, hi] = owner.equal_range(id);
      for (auto it = lo; it != hi; ++it) {
        ++inter[it->second];
      }
    }
    for (const auto& [g, n] : inter) {
      if (gt[g].cls != pred[p].cls) {
        continue;
      }
      const double iou = static_cast<double>(n) /
                         static_cast<double>(pred[p].points.size() + gt[g].points.size() - n);
      if (iou > kPanopticMatchIou) {
        candidates.emplace_back(-iou, p, g);
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<std::uint8_t> pred_used(pred.size(), 0);
  std::vector<std::uint8_t> gt_used(gt.size(), 0);
  for (const auto& [neg_iou, p, g] : candidates) {
    if (pred_used[p] != 0 || gt_used[g] != 0) {
      continue;
    }
    pred_used[p] = gt_used[g] = 1;
    PanopticCounts& c = report.classes[static_cast<std::size_t>(pred[p].cls)];
    ++c.tp;
    c.iou_sum += -neg_iou;
  }
  for (std::size_t p = 0; p < pred.size(); ++p) {
    if (pred_used[p] == 0 && pred[p].points.size() >= kPanopticMinPoints) {
      ++report.classes[static_cast<std::size_t>(pred[p].cls)].fp;
    }
  }
  for (std::size_t g = 0; g < gt.size(); ++g) {
    if (gt_used[g] == 0 && gt[g].points.size() >= kPanopticMinPoints) {
      ++report.classes[static_cast<std::size_t>(gt[g].cls)].fn;
    }
  }
}

std::vector<PanopticSegment> true_segments(const io::Frame& frame) {
  std::vector<PanopticSegment> out;
  if (!frame.has_point_labels()) {
    throw std::invalid_argument("panoptic quality: frame '" + frame.id +
                                "' has no per-point instance labels (simulated data has)");
  }
  std::map<std::int32_t, std::size_t> of_instance;
  for (const io::Object& obj : frame.objects) {
    const auto cls = io::label_class(obj.type);
    if (cls && obj.instance_id >= 0) {
      of_instance[obj.instance_id] = out.size();
      out.push_back({*cls, {}});
    }
  }
  for (std::size_t i = 0; i < frame.instance.size(); ++i) {
    const auto it = of_instance.find(frame.instance[i]);
    if (it != of_instance.end()) {
      out[it->second].points.push_back(static_cast<std::uint32_t>(i));
    }
  }
  std::erase_if(out, [](const PanopticSegment& s) { return s.points.empty(); });
  return out;
}

}  // namespace mixsup::eval
