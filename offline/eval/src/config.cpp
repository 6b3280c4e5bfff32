#include "mixsup/eval/config.hpp"

#include <cstddef>

namespace mixsup::eval {

std::string_view name(Metric metric) noexcept {
  return metric == Metric::box3d ? "3D" : "BEV";
}

std::string_view name(Interpolation interpolation) noexcept {
  return interpolation == Interpolation::r40 ? "R40" : "R11";
}

double IouThresholds::at(Metric metric, io::ObjectClass cls) const noexcept {
  const auto c = static_cast<std::size_t>(cls);
  return metric == Metric::box3d ? box3d[c] : bev[c];
}

IouThresholds strict_thresholds() noexcept {
  return {{0.7, 0.5, 0.5}, {0.7, 0.5, 0.5}};
}

IouThresholds loose_thresholds() noexcept {
  return {{0.5, 0.25, 0.25}, {0.5, 0.25, 0.25}};
}

EvalConfig EvalConfig::kitti() noexcept {
  EvalConfig c;
  c.difficulty = DifficultySource::kitti_2d;
  c.detection_min_height = true;
  c.dont_care = DontCareRule::image_box;
  return c;
}

EvalConfig EvalConfig::synthetic() noexcept {
  EvalConfig c;
  c.difficulty = DifficultySource::given;
  c.detection_min_height = false;
  c.dont_care = DontCareRule::image_box;
  return c;
}

}  // namespace mixsup::eval
