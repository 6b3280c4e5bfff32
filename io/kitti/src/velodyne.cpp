#include "mixsup/kitti/velodyne.hpp"

#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <system_error>

#include "mixsup/kitti/format_error.hpp"

namespace mixsup::kitti {

// The files are little-endian and read by a plain copy: a big-endian host would need swaps.
static_assert(std::endian::native == std::endian::little, "velodyne files are little-endian");

std::vector<geometry::Point> read_velodyne(const std::filesystem::path& file) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) {
    throw FileError(file, "cannot read velodyne scan: " + ec.message());
  }
  if (size % sizeof(geometry::Point) != 0) {
    throw FormatError(file, "size " + std::to_string(size) +
                                " bytes is not a multiple of 16 (float32 x, y, z, intensity "
                                "per point): truncated or not a velodyne scan");
  }
  std::vector<geometry::Point> points(static_cast<std::size_t>(size / sizeof(geometry::Point)));
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw FileError(file, std::string("cannot open for reading: ") + std::strerror(errno));
  }
  in.read(reinterpret_cast<char*>(points.data()), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) {
    throw FileError(
        file, "read " + std::to_string(in.gcount()) + " of " + std::to_string(size) + " bytes");
  }
  return points;
}

void write_velodyne(const std::filesystem::path& file, std::span<const geometry::Point> points) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw FileError(file, std::string("cannot open for writing: ") + std::strerror(errno));
  }
  out.write(reinterpret_cast<const char*>(points.data()),
            static_cast<std::streamsize>(points.size_bytes()));
  out.close();
  if (!out) {
    throw FileError(file, "write failed");
  }
}

}  // namespace mixsup::kitti
