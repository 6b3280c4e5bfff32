#pragma once
// velodyne/*.bin: a flat array of little-endian float32 (x, y, z, intensity), 16 bytes a point,
// no header. The same layout as geometry::Point, so a scan is read and written in one block.

#include <filesystem>
#include <span>
#include <vector>

#include "mixsup/geometry/point.hpp"

namespace mixsup::kitti {

// Throws FormatError when the size is not a multiple of 16 bytes, FileError when unreadable.
[[nodiscard]] std::vector<geometry::Point> read_velodyne(const std::filesystem::path& file);
void write_velodyne(const std::filesystem::path& file, std::span<const geometry::Point> points);

}  // namespace mixsup::kitti
