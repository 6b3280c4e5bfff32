#pragma once
// Copy-paste augmentation (GT sampling) with MixSup's rules (docs/method.md section 2): the
// database holds box labels only, a pasted object becomes a box label, and a paste is rejected if
// it overlaps a box label (or an earlier paste) in BEV or touches any cluster's circle.
//
// Objects are pasted at the pose they had in their source frame, as CenterPoint's db sampler
// does (the points then keep a plausible viewpoint); the database is built in memory from the
// frames and their label set (fast; no file format to keep in step).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/io/frame.hpp"
#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/random.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train {

struct DatabaseEntry {
  io::ObjectClass cls = io::ObjectClass::car;
  geometry::Box box{};
  // The source frame's points inside the box (3D, closed), minus the box centre (LiDAR axes).
  std::vector<geometry::Point> points;
  std::string frame_id;
  std::uint32_t frame_index = 0;  // in the frames the database was built from
  std::uint32_t object = 0;       // index into that frame's objects
};

struct DatabaseConfig {
  // Box labels with fewer points inside are left out (CenterPoint: 5 for every class).
  std::array<std::uint32_t, io::kNumObjectClasses> min_points = {5, 5, 5};
};

class GtDatabase {
 public:
  GtDatabase() = default;
  // From the box labels of set (cluster labels are never read). Throws AssignError when the set
  // does not fit the frames (labels::check_fits).
  [[nodiscard]] static GtDatabase build(std::span<const io::Frame> frames,
                                        const labels::LabelSet& set,
                                        const DatabaseConfig& config = {});

  [[nodiscard]] std::span<const DatabaseEntry> entries(io::ObjectClass cls) const noexcept {
    return by_class_[static_cast<std::size_t>(cls)];
  }
  [[nodiscard]] std::size_t size() const noexcept;
  void add(DatabaseEntry entry);

 private:
  std::array<std::vector<DatabaseEntry>, io::kNumObjectClasses> by_class_;
};

struct PasteConfig {
  // Paste attempts per sample and class (car, pedestrian, cyclist); at most this many pasted.
  std::array<std::uint32_t, io::kNumObjectClasses> attempts = {15, 8, 8};
};

struct PasteReport {
  std::array<std::uint32_t, io::kNumObjectClasses> attempted{};
  std::array<std::uint32_t, io::kNumObjectClasses> pasted{};
  std::array<std::uint32_t, io::kNumObjectClasses> rejected_box{};      // overlapped a box
  std::array<std::uint32_t, io::kNumObjectClasses> rejected_cluster{};  // touched a circle
  std::size_t removed_points = 0;  // sample points inside a pasted box, removed
  std::size_t added_points = 0;    // the pasted objects' points
};

// Distance in BEV from (x, y) to the footprint of box (0 inside or on it).
[[nodiscard]] double bev_distance_to_box(const geometry::Box& box, double x, double y) noexcept;

// Per class, draws min(attempts, entries) distinct database entries in random order and pastes
// each that passes the rules against the sample's box labels, earlier pastes and cluster
// circles (rejected if the BEV intersection area is > 0, or the footprint comes within a
// cluster's radius of its centre). Then removes the sample points inside the pasted boxes (3D;
// a cluster's points are never removed, which the circle rule guarantees anyway), appends the
// pasted points and the pasted boxes (as box labels, after the sample's), and remaps the
// clusters' point ids.
PasteReport copy_paste(const GtDatabase& database, const PasteConfig& config, labels::Rng& rng,
                       Sample& sample);

}  // namespace mixsup::train
