#pragma once
// Hand-made frames for the label tests: objects whose points fill their boxes on a grid, flat
// ground around them, and whole seeded data sets of small objects for the budget tests.

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/io/frame.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/random.hpp"

namespace mixsup::labels::testing {

inline geometry::Point point(float x, float y, float z) {
  return {x, y, z, 0.5F};
}

// Appends n x n x n points spread over the inside of box (a tight box: every point inside,
// the outermost ones a quarter step from the faces) with the object's instance id and class.
inline void add_object(io::Frame& f, io::ObjectType type, const geometry::Box& box, int n,
                       std::int32_t num_points_override = -1) {
  io::Object o;
  o.type = type;
  o.box = box;
  o.instance_id = static_cast<std::int32_t>(f.objects.size());
  const float c = std::cos(box.yaw);
  const float s = std::sin(box.yaw);
  io::PointClass pc = io::PointClass::clutter;
  if (const auto cls = io::label_class(type)) {
    pc =
        static_cast<io::PointClass>(static_cast<int>(io::PointClass::car) + static_cast<int>(*cls));
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        const auto at = [n](int q, float size) {
          return size * ((static_cast<float>(q) + 0.5F) / static_cast<float>(n) - 0.5F);
        };
        const float u = at(i, box.l);
        const float v = at(j, box.w);
        const float w = at(k, box.h);
        f.points.push_back(point(box.x + c * u - s * v, box.y + s * u + c * v, box.z + w));
        f.instance.push_back(o.instance_id);
        f.point_class.push_back(pc);
      }
    }
  }
  o.num_points = num_points_override >= 0 ? num_points_override : n * n * n;
  f.objects.push_back(o);
}

// Flat ground (z = ground_z) on a grid of the given step over [x0, x1] x [y0, y1].
inline void add_ground(io::Frame& f, float x0, float x1, float y0, float y1, float step,
                       float ground_z) {
  for (float x = x0; x <= x1; x += step) {
    for (float y = y0; y <= y1; y += step) {
      f.points.push_back(point(x, y, ground_z));
      f.instance.push_back(-1);
      f.point_class.push_back(io::PointClass::ground);
    }
  }
}

// A data set of num_frames frames with objects_per_frame label-class objects each (classes
// drawn with the given weights), plus a Van, a DontCare row and a Car with no point in every
// frame, which must never be labelled.
inline std::vector<io::Frame> make_dataset(std::size_t num_frames, std::size_t objects_per_frame,
                                           std::array<double, 3> class_weights,
                                           std::uint64_t seed) {
  Rng rng(seed);
  const double total = class_weights[0] + class_weights[1] + class_weights[2];
  std::vector<io::Frame> frames(num_frames);
  for (std::size_t f = 0; f < num_frames; ++f) {
    io::Frame& fr = frames[f];
    fr.id = std::to_string(100000 + f).substr(1);
    for (std::size_t o = 0; o < objects_per_frame; ++o) {
      const double u = uniform(rng, 0.0, total);
      const io::ObjectType type = u < class_weights[0] ? io::ObjectType::car
                                  : u < class_weights[0] + class_weights[1]
                                      ? io::ObjectType::pedestrian
                                      : io::ObjectType::cyclist;
      const geometry::Box b{static_cast<float>(o) * 6.0F, 0.0F, -1.0F, 1.0F, 0.8F, 1.5F, 0.3F};
      add_object(fr, type, b, 2);
    }
    add_object(fr, io::ObjectType::van, {-10.0F, 5.0F, -1.0F, 4.0F, 2.0F, 2.0F, 0.0F}, 2);
    io::Object dc;
    dc.type = io::ObjectType::dont_care;
    fr.objects.push_back(dc);
    io::Object empty;  // far away, no point of its own and none inside its box
    empty.type = io::ObjectType::car;
    empty.box = {80.0F, 80.0F, -1.0F, 4.0F, 1.6F, 1.5F, 0.0F};
    empty.instance_id = 9999;
    fr.objects.push_back(empty);
  }
  return frames;
}

inline void expect_same(const LabelSet& a, const LabelSet& b) {
  EXPECT_EQ(a.dataset, b.dataset);
  EXPECT_TRUE(a.config == b.config);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t f = 0; f < a.frames.size(); ++f) {
    const FrameLabels& x = a.frames[f];
    const FrameLabels& y = b.frames[f];
    EXPECT_EQ(x.frame_id, y.frame_id);
    EXPECT_EQ(x.num_objects, y.num_objects);
    EXPECT_EQ(x.skipped_empty, y.skipped_empty);
    EXPECT_EQ(x.dropped_clusters, y.dropped_clusters);
    ASSERT_EQ(x.boxes.size(), y.boxes.size()) << "frame " << f;
    for (std::size_t i = 0; i < x.boxes.size(); ++i) {
      EXPECT_EQ(x.boxes[i].object, y.boxes[i].object);
      EXPECT_EQ(x.boxes[i].cls, y.boxes[i].cls);
      EXPECT_EQ(x.boxes[i].pseudo_score, y.boxes[i].pseudo_score);
      EXPECT_EQ(x.boxes[i].seconds, y.boxes[i].seconds);
      const auto& p = x.boxes[i].box;
      const auto& q = y.boxes[i].box;
      EXPECT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z && p.l == q.l && p.w == q.w &&
                  p.h == q.h && p.yaw == q.yaw)
          << "frame " << f << " box " << i;
    }
    ASSERT_EQ(x.clusters.size(), y.clusters.size()) << "frame " << f;
    for (std::size_t i = 0; i < x.clusters.size(); ++i) {
      const auto& p = x.clusters[i];
      const auto& q = y.clusters[i];
      EXPECT_EQ(p.seconds, q.seconds);
      EXPECT_EQ(p.object, q.object);
      EXPECT_EQ(p.cls, q.cls);
      EXPECT_EQ(p.point_ids, q.point_ids);
      EXPECT_TRUE(p.centre.x == q.centre.x && p.centre.y == q.centre.y &&
                  p.centre.z == q.centre.z && p.radius == q.radius)
          << "frame " << f << " cluster " << i;
    }
  }
}

}  // namespace mixsup::labels::testing
