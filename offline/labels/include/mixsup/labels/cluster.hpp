#pragma once
// Box and cluster labels (docs/method.md section 2).

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::labels {

// Copy-paste keeps pasted objects this far (in BEV) beyond a cluster's outermost point.
inline constexpr float kClusterRadiusMargin = 0.25F;

// The object of a cluster that names no ground-truth object: an automatic cluster
// (offline/autolabel) is cut from the points by geometry and image masks, not drawn around a
// known object, and may be a false positive.
inline constexpr std::uint32_t kNoObject = 0xFFFFFFFFU;

struct BoxLabel {
  std::uint32_t object = 0;  // index into the frame's io::Frame::objects, or kNoObject
  io::ObjectClass cls = io::ObjectClass::car;
  geometry::Box box{};  // LiDAR frame, 7-DoF
  // 0 for a human label. > 0: a pseudo box of self-training (pseudo_boxes.hpp), the score of
  // the prediction that replaced the object's cluster; the object was paid for as a cluster.
  float pseudo_score = 0.0F;
  // Seconds a person spent drawing it (`mixsup annotate`); absent for simulated labels, so
  // their files stay as they were.
  std::optional<float> seconds{};

  [[nodiscard]] bool is_pseudo() const noexcept { return pseudo_score > 0.0F; }
};

struct ClusterLabel {
  std::uint32_t object = 0;  // index into the frame's io::Frame::objects, or kNoObject
  io::ObjectClass cls = io::ObjectClass::car;
  // Indices into the frame's points, ascending and distinct. 32 bits keep thousands of frames of
  // clusters in memory; a frame holds far fewer than 2^32 points.
  std::vector<std::uint32_t> point_ids;
  geometry::Vec3 centre{};  // per axis, the midpoint of the min and max over the points
  float radius = 0.0F;      // max BEV distance of a point from the centre + kClusterRadiusMargin
  std::optional<float> seconds{};  // as BoxLabel::seconds

  [[nodiscard]] std::size_t size() const noexcept { return point_ids.size(); }
};

// A cluster label over the given points of a frame: sorts and de-duplicates the ids and computes
// the centre and radius. Throws LabelError for an empty cluster (it has no centre) or an id
// outside the frame.
[[nodiscard]] ClusterLabel make_cluster(std::span<const geometry::Point> points,
                                        std::vector<std::uint32_t> point_ids, io::ObjectClass cls,
                                        std::uint32_t object);

// Ids of the points inside box (closed, geometry::points_in_box), ascending.
[[nodiscard]] std::vector<std::uint32_t> point_ids_in_box(std::span<const geometry::Point> points,
                                                          const geometry::Box& box,
                                                          geometry::Region region);

}  // namespace mixsup::labels
