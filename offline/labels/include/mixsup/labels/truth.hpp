#pragma once
// Which points truly belong to each object of a frame. Where the frame has per-point instance
// labels and the object an instance id (synthetic data), an object's points are those carrying
// its id; otherwise (KITTI) they are the points inside its true box (3D, closed). DontCare rows
// own no points.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "mixsup/io/frame.hpp"

namespace mixsup::labels {

class FrameTruth {
 public:
  // Keeps a reference to frame: the frame must outlive this object.
  explicit FrameTruth(const io::Frame& frame);

  [[nodiscard]] std::uint32_t count(std::size_t object) const;
  [[nodiscard]] bool contains(std::size_t object, std::uint32_t point) const;
  [[nodiscard]] std::vector<std::uint32_t> point_ids(std::size_t object) const;
  [[nodiscard]] bool by_instance(std::size_t object) const { return by_instance_.at(object) != 0; }

 private:
  const io::Frame* frame_;
  std::vector<std::uint8_t> by_instance_;                   // per object
  std::unordered_map<std::int32_t, std::uint32_t> counts_;  // points per instance id
  std::vector<std::vector<std::uint32_t>> box_points_;      // per object, if not by_instance
};

}  // namespace mixsup::labels
