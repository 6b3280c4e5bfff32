#include "mixsup/labels/truth.hpp"

#include <algorithm>

#include "mixsup/labels/cluster.hpp"

namespace mixsup::labels {

FrameTruth::FrameTruth(const io::Frame& frame)
    : frame_(&frame), by_instance_(frame.objects.size(), 0), box_points_(frame.objects.size()) {
  const bool labelled = frame.has_point_labels();
  if (labelled) {
    for (const std::int32_t id : frame.instance) {
      if (id >= 0) {
        ++counts_[id];
      }
    }
  }
  for (std::size_t o = 0; o < frame.objects.size(); ++o) {
    const io::Object& obj = frame.objects[o];
    if (obj.type == io::ObjectType::dont_care) {
      continue;
    }
    if (labelled && obj.instance_id >= 0) {
      by_instance_[o] = 1;
    } else {
      box_points_[o] = point_ids_in_box(frame.points, obj.box, geometry::Region::box3d);
    }
  }
}

std::uint32_t FrameTruth::count(std::size_t object) const {
  if (by_instance_.at(object) != 0) {
    const auto it = counts_.find(frame_->objects[object].instance_id);
    return it == counts_.end() ? 0U : it->second;
  }
  return static_cast<std::uint32_t>(box_points_.at(object).size());
}

bool FrameTruth::contains(std::size_t object, std::uint32_t point) const {
  if (by_instance_.at(object) != 0) {
    return point < frame_->instance.size() &&
           frame_->instance[point] == frame_->objects[object].instance_id;
  }
  const auto& ids = box_points_.at(object);
  return std::binary_search(ids.begin(), ids.end(), point);
}

std::vector<std::uint32_t> FrameTruth::point_ids(std::size_t object) const {
  if (by_instance_.at(object) == 0) {
    return box_points_.at(object);
  }
  std::vector<std::uint32_t> ids;
  const std::int32_t id = frame_->objects[object].instance_id;
  for (std::size_t i = 0; i < frame_->instance.size(); ++i) {
    if (frame_->instance[i] == id) {
      ids.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return ids;
}

}  // namespace mixsup::labels
