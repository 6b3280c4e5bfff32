#pragma once
// Hand-made ground truth and predictions for the evaluator's tests: objects on a grid, far
// enough apart that only a box and its own detection overlap.

#include <cstddef>
#include <vector>

#include "mixsup/io/frame.hpp"

namespace mixsup::eval::testing {

inline io::Object object(io::ObjectType type, float x, float y,
                         io::Difficulty difficulty = io::Difficulty::easy) {
  io::Object o;
  o.type = type;
  const bool car =
      type == io::ObjectType::car || type == io::ObjectType::van || type == io::ObjectType::truck;
  o.box = car ? geometry::Box{x, y, -0.9F, 4.0F, 2.0F, 1.5F, 0.3F}
              : geometry::Box{x, y, -0.9F, 0.8F, 0.6F, 1.7F, 0.3F};
  o.difficulty = difficulty;
  // A tall, untruncated, unoccluded 2-D box: Easy by KITTI's table, above every min height.
  o.bbox2d = {100.0F + x, 100.0F, 140.0F + x, 160.0F};
  return o;
}

inline io::Object detection(const io::Object& gt, float score) {
  io::Object d = gt;
  if (d.type == io::ObjectType::van) {
    d.type = io::ObjectType::car;
  }
  if (d.type == io::ObjectType::person_sitting) {
    d.type = io::ObjectType::pedestrian;
  }
  d.score = score;
  d.difficulty = io::Difficulty::unknown;
  return d;
}

struct Scene {
  std::vector<std::vector<io::Object>> gt;
  std::vector<std::vector<io::Object>> det;
};

// n objects of `type` over `frames` frames, 10 m apart; every one detected with a distinct
// score: the k-th object scores 0.9 - 0.8 k / n, so 0.9 down to just above 0.1.
inline Scene grid(io::ObjectType type, std::size_t n, std::size_t frames = 4) {
  Scene s;
  s.gt.resize(frames);
  s.det.resize(frames);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t f = k % frames;
    const auto x = static_cast<float>(10 * (k / frames));
    const io::Object gt = object(type, x, 20.0F);
    s.gt[f].push_back(gt);
    s.det[f].push_back(detection(gt, 0.9F - 0.8F * static_cast<float>(k) / static_cast<float>(n)));
  }
  return s;
}

}  // namespace mixsup::eval::testing
