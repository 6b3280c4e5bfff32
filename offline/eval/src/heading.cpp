#include "mixsup/eval/heading.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "mixsup/geometry/iou.hpp"

namespace mixsup::eval {

double yaw_error(double a, double b) noexcept {
  double d = std::fmod(std::fabs(a - b), 2.0 * std::numbers::pi);
  return d > std::numbers::pi ? 2.0 * std::numbers::pi - d : d;
}

std::array<HeadingStats, io::kNumObjectClasses> heading_flips(std::span<const FrameObjects> frames,
                                                              const EvalConfig& config,
                                                              double min_score,
                                                              std::int32_t min_points) {
  std::array<HeadingStats, io::kNumObjectClasses> out{};
  for (const FrameObjects& f : frames) {
    for (int c = 0; c < io::kNumObjectClasses; ++c) {
      const auto cls = static_cast<io::ObjectClass>(c);
      std::vector<const io::Object*> gt;
      for (const io::Object& o : f.ground_truth) {
        if (io::label_class(o.type) == cls && o.difficulty != io::Difficulty::unknown) {
          gt.push_back(&o);
        }
      }
      std::vector<const io::Object*> det;
      for (const io::Object& o : f.predictions) {
        if (io::label_class(o.type) == cls && static_cast<double>(o.score) >= min_score) {
          det.push_back(&o);
        }
      }
      std::stable_sort(det.begin(), det.end(), [](const io::Object* a, const io::Object* b) {
        return a->score > b->score;
      });
      std::vector<bool> taken(gt.size(), false);
      const double min_iou = config.iou.at(Metric::bev, cls);
      HeadingStats& s = out[static_cast<std::size_t>(c)];
      for (const io::Object* d : det) {
        double best = min_iou;
        std::size_t best_i = gt.size();
        for (std::size_t i = 0; i < gt.size(); ++i) {
          const double dx = static_cast<double>(d->box.x) - gt[i]->box.x;
          const double dy = static_cast<double>(d->box.y) - gt[i]->box.y;
          const double r = 0.5 * (std::hypot(static_cast<double>(d->box.l), d->box.w) +
                                  std::hypot(static_cast<double>(gt[i]->box.l), gt[i]->box.w));
          if (taken[i] || dx * dx + dy * dy > r * r) {
            continue;  // taken, or the footprints cannot meet
          }
          const auto iou = static_cast<double>(geometry::iou_bev(d->box, gt[i]->box));
          if (iou > best) {
            best = iou;
            best_i = i;
          }
        }
        if (best_i == gt.size()) {
          continue;
        }
        taken[best_i] = true;
        const bool flipped = yaw_error(d->box.yaw, gt[best_i]->box.yaw) > std::numbers::pi / 2.0;
        ++s.matched;
        s.flipped += flipped ? 1 : 0;
        if (gt[best_i]->num_points >= min_points) {
          ++s.matched_dense;
          s.flipped_dense += flipped ? 1 : 0;
        }
      }
    }
  }
  return out;
}

}  // namespace mixsup::eval
