#pragma once
// A training sample: the points of one frame and its mixed-grained labels, in the form the
// augmentation changes and the assignment reads.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/labels/label_set.hpp"

namespace mixsup::train {

struct SampleBox {
  io::ObjectClass cls = io::ObjectClass::car;
  geometry::Box box{};
};

struct SampleCluster {
  io::ObjectClass cls = io::ObjectClass::car;
  geometry::Vec3 centre{};  // per axis, the midpoint of the min and max over its points
  float radius = 0.0F;      // max BEV distance of a point from the centre + 0.25 m
  // Indices into Sample::points, ascending. Kept so the augmentation can recompute the centre
  // after a rotation (the extents' midpoint does not rotate with the points). May be empty for
  // a cluster known only by centre and radius; then the centre is transformed as a point.
  std::vector<std::uint32_t> point_ids;
};

struct Sample {
  std::string frame_id;
  std::vector<geometry::Point> points;
  std::vector<SampleBox> boxes;
  std::vector<SampleCluster> clusters;
};

// The sample of one labelled frame. Throws AssignError when the labels name another frame, a
// cluster point id lies outside the frame, or a box is invalid (geometry::check_box).
[[nodiscard]] Sample make_sample(const io::Frame& frame, const labels::FrameLabels& labels);

// Recomputes centre and radius of every cluster that has point ids, from the sample's points,
// exactly as labels::make_cluster defines them.
void refresh_cluster_centres(Sample& sample);

// Per axis, the midpoint of the min and max over the sample's points inside box (3D, closed):
// the "cluster centre" of a box label (docs/method.md section 3). The box centre when no point is
// inside.
[[nodiscard]] geometry::Vec3 box_cluster_centre(std::span<const geometry::Point> points,
                                                const geometry::Box& box);

}  // namespace mixsup::train
