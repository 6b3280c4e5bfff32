#pragma once
// A data set on disk in the KITTI object layout, shared by real and synthetic data:
//   DIR/velodyne/NNNNNN.bin      points (required)
//   DIR/calib/NNNNNN.txt         calibration (required when labels exist)
//   DIR/label_2/NNNNNN.txt       label rows (absent for a test split: no objects)
//   DIR/point_labels/NNNNNN.bin  synthetic data only: per point int32 instance, uint8 class
// The byte layout of point_labels is in io/kitti/README.md.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mixsup/io/frame.hpp"

namespace mixsup::kitti {

// The frame ids (file stems of velodyne/*.bin), sorted. Throws FileError if DIR/velodyne is
// not a directory.
[[nodiscard]] std::vector<std::string> list_frames(const std::filesystem::path& dir);

// Points, calib, objects and (when present) point labels of one frame. Fills each object's
// num_points (count_points) and difficulty (kitti_difficulty); with point labels, object k
// (the k-th label row) gets instance_id k.
[[nodiscard]] io::Frame read_frame(const std::filesystem::path& dir, const std::string& id);

// Writes velodyne, calib (when frame.calib is set; required when there are objects), label_2
// (always, empty when there are no objects) and, when frame.has_point_labels(), point_labels.
// A point's instance id is written as the row of the object with that instance_id, or -1 when
// no object has it (clutter).
void write_frame(const std::filesystem::path& dir, const io::Frame& frame);

// Per-point labels of one frame; both vectors have one entry per point.
struct PointLabels {
  std::vector<std::int32_t> instance;  // label_2 row of the object, -1 for none
  std::vector<io::PointClass> point_class;
};
[[nodiscard]] PointLabels read_point_labels(const std::filesystem::path& file);
void write_point_labels(const std::filesystem::path& file, const PointLabels& labels);

// num_points of every object but DontCare (which gets 0): with point labels the points whose
// instance is the object's instance_id, else the points inside its box (Region::box3d).
void count_points(io::Frame& frame);

}  // namespace mixsup::kitti
