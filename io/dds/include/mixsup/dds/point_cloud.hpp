#pragma once
// sensor_msgs/PointCloud2 <-> mixsup points. parse_layout validates a cloud's self-description
// once per message (every size overflow-checked, nothing trusted); read_points then copies the
// points out with unaligned reads, either byte order. Neither allocates nor throws.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>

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
  missing_intensity,      // no intensity field while IntensityOptions::missing is refuse
};
[[nodiscard]] const char* to_string(CloudFault fault) noexcept;

// The model's intensity convention is reflectance in [0, 1] (KITTI's, what the shipped weights
// were trained on). A cloud's intensity of any numeric datatype is converted to it: the raw
// value times a scale (IntensityOptions::scale, else the datatype's default below), clamped to
// [0, 1] (a NaN reads as 0, an infinity clamps like any value out of range).
//
//   datatype  default scale    so that
//   INT8      1 / 127          127 -> 1 (negative values clamp to 0)
//   UINT8     1 / 255          255 -> 1 (Autoware PointXYZIRC)
//   INT16     1 / 32767
//   UINT16    1 / 65535        65535 -> 1 (Ouster reflectivity)
//   INT32     1 / 2147483647
//   UINT32    1 / 4294967295
//   FLOAT32   1                passed through (KITTI, mixsup replay)
//   FLOAT64   1                passed through
// Velodyne's driver sends FLOAT32 0..255: it needs scale = 1 / 255.
enum class MissingIntensity : std::uint8_t {
  fill,    // a cloud without an intensity field is served, every point's intensity = fill
  refuse,  // it is refused with CloudFault::missing_intensity
};

struct IntensityOptions {
  float scale = 0.0F;        // > 0: multiplies the raw value of any datatype; 0: the default above
  std::string_view field{};  // the field to read; empty: "intensity", else "i", else "reflectivity"
  MissingIntensity missing = MissingIntensity::fill;
  float fill = 0.0F;  // in [0, 1]
};

// The default scale of a PointField datatype (table above); 0 for an unknown datatype.
[[nodiscard]] float default_intensity_scale(std::uint8_t datatype) noexcept;
// Null when the options are usable, else what is wrong (scale negative or not finite, fill
// outside [0, 1]). Start-up code checks it once.
[[nodiscard]] const char* check(const IntensityOptions& options) noexcept;

struct CloudLayout {
  std::uint32_t x_offset = 0;
  std::uint32_t y_offset = 0;
  std::uint32_t z_offset = 0;
  std::uint32_t intensity_offset = 0;
  std::uint8_t intensity_type = 0;  // a point_field datatype; 0: no intensity (reads as fill)
  float intensity_scale = 1.0F;     // raw value -> [0, 1] before the clamp
  float intensity_fill = 0.0F;      // every point's intensity when intensity_type is 0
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

// Fields are found by name: "x", "y", "z", and the intensity field (IntensityOptions::field,
// else "intensity", else "i", else "reflectivity"). Extra fields are allowed and ignored; so is
// padding inside a point and after each row. `intensity` must pass check().
[[nodiscard]] CloudFault parse_layout(const sensor_msgs_msg_dds__PointCloud2_& msg,
                                      std::uint64_t max_points, CloudLayout& out,
                                      const IntensityOptions& intensity = {}) noexcept;

// The region points are kept in, half-open on every axis like the detector's grid (min <= v <
// max, the pillariser's own test): culling with the model's grid while copying keeps exactly
// the points the pillariser would keep, so the output's room holds in-grid points only. The
// default keeps every finite point.
struct PointBox {
  float x_min = -std::numeric_limits<float>::infinity();
  float x_max = std::numeric_limits<float>::infinity();
  float y_min = -std::numeric_limits<float>::infinity();
  float y_max = std::numeric_limits<float>::infinity();
  float z_min = -std::numeric_limits<float>::infinity();
  float z_max = std::numeric_limits<float>::infinity();
};

// A rigid transform applied to every point as it is read: p' = r p + t (r row-major). The
// node uses it to bring a cloud from its own frame into the model's before the box test.
struct PointTransform {
  float r[9] = {1.0F, 0.0F, 0.0F, 0.0F, 1.0F, 0.0F, 0.0F, 0.0F, 1.0F};
  float t[3] = {0.0F, 0.0F, 0.0F};
  bool identity = true;  // skip the arithmetic (points copied bit for bit)

  // p <- r p + t, in place (identity or not: callers test `identity` to skip it).
  void apply(float& x, float& y, float& z) const noexcept {
    const float sx = x;
    const float sy = y;
    const float sz = z;
    x = r[0] * sx + r[1] * sy + r[2] * sz + t[0];
    y = r[3] * sx + r[4] * sy + r[5] * sz + t[1];
    z = r[6] * sx + r[7] * sy + r[8] * sz + t[2];
  }
};

// What one read_points call saw.
struct ReadStats {
  std::size_t finite = 0;             // points with finite x, y and z
  std::size_t non_finite = 0;         // skipped: x, y or z not finite
  std::size_t outside = 0;            // finite points outside the box (skipped)
  std::size_t written = 0;            // points written to out
  std::size_t over_capacity = 0;      // finite points inside the box beyond out.size()
  std::size_t intensity_clamped = 0;  // written points whose converted intensity lay outside
                                      // [0, 1] or was not finite (then clamped, or 0)
};

// Writes the cloud's points with finite x, y and z inside `box` into out (up to out.size()), in
// row-major order, intensity converted as the layout says; returns how many were written.
// `layout` must come from parse_layout of this very message.
std::size_t read_points(const sensor_msgs_msg_dds__PointCloud2_& msg, const CloudLayout& layout,
                        const PointBox& box, std::span<geometry::Point> out,
                        ReadStats& stats) noexcept;
// The same with every point moved by `transform` first (the box is in the moved frame).
std::size_t read_points(const sensor_msgs_msg_dds__PointCloud2_& msg, const CloudLayout& layout,
                        const PointTransform& transform, const PointBox& box,
                        std::span<geometry::Point> out, ReadStats& stats) noexcept;
// The same with the default box (every finite point).
std::size_t read_points(const sensor_msgs_msg_dds__PointCloud2_& msg, const CloudLayout& layout,
                        std::span<geometry::Point> out, ReadStats& stats) noexcept;

// Writes the cloud's points with finite x, y and z into out (up to out.size()), in row-major
// order; counts the others in non_finite. Returns how many finite points the cloud holds,
// which exceeds out.size() when the cloud was truncated. A NaN intensity reads as 0
// (the pillar features would carry a NaN into every layer). `layout` must come from
// parse_layout of this very message. (The ReadStats overload above, without its counts.)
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
