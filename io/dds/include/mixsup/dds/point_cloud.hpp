#pragma once
// sensor_msgs/PointCloud2 <-> mixsup points. parse_layout validates a cloud's self-description
// once per message (every size overflow-checked, nothing trusted); read_points then copies the
// points out with unaligned reads, either byte order. Neither allocates nor throws.

#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/dds/types.hpp"
#include "mixsup/geometry/point.hpp"

namespace mixsup::dds {

enum class CloudFault : std::uint8_t {
  none,
  empty_fields,           // no fields at all
  missing_xyz,            // no field named x, y or z
  bad_xyz_type,           // x, y and z must be FLOAT32 with count 1
  bad_intensity_type,     // the intensity field's datatype is not 1..8, or its count is 0
  field_past_point_step,  // a field used ends beyond point_step
  fields_overlap,         // two fields used share bytes
  zero_point_step,        // point_step == 0 while fields are declared
  row_step_short,         // row_step < width * point_step
  data_short,             // data is shorter than row_step * height
  too_many_points,        // width * height above the caller's cap
  size_overflow,          // row_step * height beyond what a DDS sequence can carry (2^32 - 1)
};
[[nodiscard]] const char* to_string(CloudFault fault) noexcept;

struct CloudLayout {
  std::uint32_t x_offset = 0;
  std::uint32_t y_offset = 0;
  std::uint32_t z_offset = 0;
  std::uint32_t intensity_offset = 0;
  std::uint8_t intensity_type = 0;  // a point_field datatype; 0: no intensity (reads as 0)
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  bool big_endian = false;
  bool swap = false;  // the cloud's byte order differs from this host's
  [[nodiscard]] std::uint64_t points() const noexcept {
    return std::uint64_t{width} * std::uint64_t{height};
  }
};

// Fields are found by name: "x", "y", "z", and "intensity" (else "i", else "reflectivity").
// Extra fields are allowed and ignored; so is padding inside a point and after each row.
[[nodiscard]] CloudFault parse_layout(const sensor_msgs_msg_dds__PointCloud2_& msg,
                                      std::uint64_t max_points, CloudLayout& out) noexcept;

// Writes the cloud's points with finite x, y and z into out (up to out.size()), in row-major
// order; counts the others in non_finite. Returns how many finite points the cloud holds,
// which exceeds out.size() when the cloud was truncated. A non-finite intensity reads as 0
// (the pillar features would carry a NaN into every layer). `layout` must come from
// parse_layout of this very message.
[[nodiscard]] std::size_t read_points(const sensor_msgs_msg_dds__PointCloud2_& msg,
                                      const CloudLayout& layout, std::span<geometry::Point> out,
                                      std::size_t& non_finite) noexcept;

// Bytes of each field name buffer reserve_point_cloud makes (NUL included).
inline constexpr std::size_t kFieldNameCapacity = 16;

// Prepares msg (whatever it held is freed) for clouds of up to max_points, to write from or to
// take into: room for four fields with name buffers of kFieldNameCapacity bytes, a data buffer
// of 16 * max_points bytes and a frame_id buffer of kFrameIdCapacity bytes (_length 0 for
// all). False when 16 * max_points exceeds a DDS sequence. Start-up code: it allocates.
[[nodiscard]] bool reserve_point_cloud(sensor_msgs_msg_dds__PointCloud2_& msg,
                                       std::uint32_t max_points);

// Fills a message prepared by reserve_point_cloud: x, y, z, intensity FLOAT32 at 0, 4, 8, 12,
// point_step 16, height 1, row_step 16 * n, this host's byte order, is_dense. Writes the
// points that fit the data buffer and returns how many; a frame_id longer than
// kFrameIdCapacity - 1 is truncated. No allocation.
std::size_t fill_cloud(std::span<const geometry::Point> points, std::int64_t stamp_ns,
                       const char* frame_id, sensor_msgs_msg_dds__PointCloud2_& msg) noexcept;

}  // namespace mixsup::dds
