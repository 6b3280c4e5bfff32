#include "mixsup/dds/point_cloud.hpp"

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "mixsup/dds/sample.hpp"
#include "mixsup/dds/time.hpp"

namespace mixsup::dds {
namespace {

constexpr bool kHostBigEndian = std::endian::native == std::endian::big;
constexpr std::uint32_t kPointBytes = 16;
constexpr std::uint64_t kMaxSequenceBytes = std::numeric_limits<std::uint32_t>::max();

// Bytes of one element of a PointField datatype; 0 for an unknown datatype.
std::uint32_t datatype_size(std::uint8_t datatype) noexcept {
  switch (datatype) {
    case point_field::kInt8:
    case point_field::kUint8:
      return 1;
    case point_field::kInt16:
    case point_field::kUint16:
      return 2;
    case point_field::kInt32:
    case point_field::kUint32:
    case point_field::kFloat32:
      return 4;
    case point_field::kFloat64:
      return 8;
    default:
      return 0;
  }
}

const sensor_msgs_msg_dds__PointField_* find_field(const sensor_msgs_msg_dds__PointCloud2_& msg,
                                                   std::string_view name) noexcept {
  for (std::uint32_t i = 0; i < msg.fields._length; ++i) {
    const sensor_msgs_msg_dds__PointField_& field = msg.fields._buffer[i];
    if (field.name != nullptr && std::string_view(field.name) == name) {
      return &field;
    }
  }
  return nullptr;
}

struct Extent {
  std::uint64_t begin;
  std::uint64_t end;
};

Extent extent_of(const sensor_msgs_msg_dds__PointField_& field) noexcept {
  // offset < 2^32, size <= 8 and count < 2^32: the end fits in 64 bits.
  const std::uint64_t begin = field.offset;
  return {begin, begin + std::uint64_t{datatype_size(field.datatype)} * field.count};
}

template <class U>
U byte_swap(U u) noexcept {
  if constexpr (sizeof(U) == 2) {
    return __builtin_bswap16(u);
  } else if constexpr (sizeof(U) == 4) {
    return __builtin_bswap32(u);
  } else {
    static_assert(sizeof(U) == 8);
    return __builtin_bswap64(u);
  }
}

// An unaligned load of a T stored at p in the cloud's byte order.
template <class T>
T load(const std::uint8_t* p, bool swap) noexcept {
  T value;
  if constexpr (sizeof(T) == 1) {
    std::memcpy(&value, p, 1);
  } else {
    using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                 std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
    U bits;
    std::memcpy(&bits, p, sizeof(U));
    if (swap) {
      bits = byte_swap(bits);
    }
    std::memcpy(&value, &bits, sizeof(T));
  }
  return value;
}

float load_raw_intensity(const std::uint8_t* p, std::uint8_t datatype, bool swap) noexcept {
  float value = 0.0F;
  switch (datatype) {
    case point_field::kInt8:
      value = static_cast<float>(load<std::int8_t>(p, swap));
      break;
    case point_field::kUint8:
      value = static_cast<float>(load<std::uint8_t>(p, swap));
      break;
    case point_field::kInt16:
      value = static_cast<float>(load<std::int16_t>(p, swap));
      break;
    case point_field::kUint16:
      value = static_cast<float>(load<std::uint16_t>(p, swap));
      break;
    case point_field::kInt32:
      value = static_cast<float>(load<std::int32_t>(p, swap));
      break;
    case point_field::kUint32:
      value = static_cast<float>(load<std::uint32_t>(p, swap));
      break;
    case point_field::kFloat32:
      value = load<float>(p, swap);
      break;
    case point_field::kFloat64:
      value = static_cast<float>(load<double>(p, swap));
      break;
    default:
      return 0.0F;
  }
  return value;
}

// The raw value times the layout's scale, clamped to [0, 1] (non-finite: 0); `clamped` is
// bumped when the value had to change.
float load_intensity(const std::uint8_t* p, const CloudLayout& layout,
                     std::size_t& clamped) noexcept {
  const float value =
      load_raw_intensity(p, layout.intensity_type, layout.swap) * layout.intensity_scale;
  if (value >= 0.0F && value <= 1.0F) {
    return value;
  }
  ++clamped;
  if (value > 1.0F) {
    return 1.0F;
  }
  return 0.0F;  // negative or NaN (NaN fails every comparison)
}

}  // namespace

float default_intensity_scale(std::uint8_t datatype) noexcept {
  switch (datatype) {
    case point_field::kInt8:
      return 1.0F / 127.0F;
    case point_field::kUint8:
      return 1.0F / 255.0F;
    case point_field::kInt16:
      return 1.0F / 32767.0F;
    case point_field::kUint16:
      return 1.0F / 65535.0F;
    case point_field::kInt32:
      return static_cast<float>(1.0 / 2147483647.0);
    case point_field::kUint32:
      return static_cast<float>(1.0 / 4294967295.0);
    case point_field::kFloat32:
    case point_field::kFloat64:
      return 1.0F;
    default:
      return 0.0F;
  }
}

const char* check(const IntensityOptions& options) noexcept {
  if (!std::isfinite(options.scale) || options.scale < 0.0F) {
    return "intensity scale must be a finite number >= 0 (0: the datatype's default)";
  }
  if (!(options.fill >= 0.0F && options.fill <= 1.0F)) {
    return "intensity fill must lie in [0, 1]";
  }
  return nullptr;
}

const char* to_string(CloudFault fault) noexcept {
  switch (fault) {
    case CloudFault::none:
      return "none";
    case CloudFault::empty_fields:
      return "empty_fields";
    case CloudFault::missing_xyz:
      return "missing_xyz";
    case CloudFault::bad_xyz_type:
      return "bad_xyz_type";
    case CloudFault::bad_intensity_type:
      return "bad_intensity_type";
    case CloudFault::field_past_point_step:
      return "field_past_point_step";
    case CloudFault::fields_overlap:
      return "fields_overlap";
    case CloudFault::zero_point_step:
      return "zero_point_step";
    case CloudFault::row_step_short:
      return "row_step_short";
    case CloudFault::data_short:
      return "data_short";
    case CloudFault::too_many_points:
      return "too_many_points";
    case CloudFault::size_overflow:
      return "size_overflow";
    case CloudFault::missing_intensity:
      return "missing_intensity";
  }
  return "unknown";
}

CloudFault parse_layout(const sensor_msgs_msg_dds__PointCloud2_& msg, std::uint64_t max_points,
                        CloudLayout& out, const IntensityOptions& options) noexcept {
  out = CloudLayout{};
  if (msg.fields._length == 0 || msg.fields._buffer == nullptr) {
    return CloudFault::empty_fields;
  }
  const std::array<const sensor_msgs_msg_dds__PointField_*, 3> xyz = {
      find_field(msg, "x"), find_field(msg, "y"), find_field(msg, "z")};
  for (const auto* field : xyz) {
    if (field == nullptr) {
      return CloudFault::missing_xyz;
    }
  }
  for (const auto* field : xyz) {
    if (field->datatype != point_field::kFloat32 || field->count != 1) {
      return CloudFault::bad_xyz_type;
    }
  }
  const sensor_msgs_msg_dds__PointField_* intensity = nullptr;
  if (!options.field.empty()) {
    intensity = find_field(msg, options.field);
  } else {
    for (const char* name : {"intensity", "i", "reflectivity"}) {
      intensity = find_field(msg, name);
      if (intensity != nullptr) {
        break;
      }
    }
  }
  if (intensity != nullptr && (datatype_size(intensity->datatype) == 0 || intensity->count == 0)) {
    return CloudFault::bad_intensity_type;
  }
  if (intensity == nullptr && options.missing == MissingIntensity::refuse) {
    return CloudFault::missing_intensity;
  }
  if (msg.point_step == 0) {
    return CloudFault::zero_point_step;
  }

  std::array<Extent, 4> used{};
  std::size_t n_used = 0;
  for (const auto* field : xyz) {
    used[n_used++] = extent_of(*field);
  }
  if (intensity != nullptr) {
    used[n_used++] = extent_of(*intensity);
  }
  for (std::size_t i = 0; i < n_used; ++i) {
    if (used[i].end > msg.point_step) {
      return CloudFault::field_past_point_step;
    }
  }
  for (std::size_t i = 0; i < n_used; ++i) {
    for (std::size_t j = i + 1; j < n_used; ++j) {
      if (used[i].begin < used[j].end && used[j].begin < used[i].end) {
        return CloudFault::fields_overlap;
      }
    }
  }

  // Each product below multiplies two 32-bit values, so it fits 64 bits exactly; what can
  // overflow is the 32-bit length of the DDS sequence that must hold the bytes.
  const std::uint64_t points = std::uint64_t{msg.width} * std::uint64_t{msg.height};
  if (points > max_points) {
    return CloudFault::too_many_points;
  }
  if (std::uint64_t{msg.width} * std::uint64_t{msg.point_step} > msg.row_step) {
    return CloudFault::row_step_short;
  }
  const std::uint64_t bytes = std::uint64_t{msg.row_step} * std::uint64_t{msg.height};
  if (bytes > kMaxSequenceBytes) {
    return CloudFault::size_overflow;
  }
  const std::uint64_t have = msg.data._buffer == nullptr ? 0 : msg.data._length;
  if (have < bytes) {
    return CloudFault::data_short;
  }

  out.x_offset = xyz[0]->offset;
  out.y_offset = xyz[1]->offset;
  out.z_offset = xyz[2]->offset;
  if (intensity != nullptr) {
    out.intensity_offset = intensity->offset;
    out.intensity_type = intensity->datatype;
    out.intensity_scale =
        options.scale > 0.0F ? options.scale : default_intensity_scale(intensity->datatype);
  }
  out.intensity_fill = options.fill;
  out.point_step = msg.point_step;
  out.row_step = msg.row_step;
  out.width = msg.width;
  out.height = msg.height;
  out.big_endian = msg.is_bigendian;
  out.swap = msg.is_bigendian != kHostBigEndian;
  return CloudFault::none;
}

std::size_t read_points(const sensor_msgs_msg_dds__PointCloud2_& msg, const CloudLayout& layout,
                        const PointBox& box, std::span<geometry::Point> out,
                        ReadStats& stats) noexcept {
  return read_points(msg, layout, PointTransform{}, box, out, stats);
}

std::size_t read_points(const sensor_msgs_msg_dds__PointCloud2_& msg, const CloudLayout& layout,
                        const PointTransform& tf, const PointBox& box,
                        std::span<geometry::Point> out, ReadStats& stats) noexcept {
  stats = ReadStats{};
  // parse_layout proved height * row_step <= data._length (< 2^32), so every offset below
  // fits size_t and stays inside the data.
  const std::uint8_t* data = msg.data._buffer;
  const std::size_t room = out.size();
  std::size_t written = 0;
  for (std::uint32_t row = 0; row < layout.height; ++row) {
    const std::uint8_t* row_start = data + std::size_t{row} * layout.row_step;
    for (std::uint32_t col = 0; col < layout.width; ++col) {
      const std::uint8_t* p = row_start + std::size_t{col} * layout.point_step;
      float x = load<float>(p + layout.x_offset, layout.swap);
      float y = load<float>(p + layout.y_offset, layout.swap);
      float z = load<float>(p + layout.z_offset, layout.swap);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        ++stats.non_finite;
        continue;
      }
      if (!tf.identity) {
        tf.apply(x, y, z);
      }
      ++stats.finite;
      if (!(x >= box.x_min && x < box.x_max && y >= box.y_min && y < box.y_max && z >= box.z_min &&
            z < box.z_max)) {
        ++stats.outside;
        continue;
      }
      if (written == room) {
        ++stats.over_capacity;
        continue;
      }
      const float intensity =
          layout.intensity_type == 0
              ? layout.intensity_fill
              : load_intensity(p + layout.intensity_offset, layout, stats.intensity_clamped);
      out[written++] = geometry::Point{x, y, z, intensity};
    }
  }
  stats.written = written;
  return written;
}

std::size_t read_points(const sensor_msgs_msg_dds__PointCloud2_& msg, const CloudLayout& layout,
                        std::span<geometry::Point> out, ReadStats& stats) noexcept {
  return read_points(msg, layout, PointBox{}, out, stats);
}

std::size_t read_points(const sensor_msgs_msg_dds__PointCloud2_& msg, const CloudLayout& layout,
                        std::span<geometry::Point> out, std::size_t& non_finite) noexcept {
  ReadStats stats;
  (void)read_points(msg, layout, out, stats);
  non_finite = stats.non_finite;
  return stats.finite;
}

bool reserve_point_cloud(sensor_msgs_msg_dds__PointCloud2_& msg, std::uint32_t max_points) {
  if (std::uint64_t{max_points} * kPointBytes > kMaxSequenceBytes) {
    return false;
  }
  dds_sample_free(&msg, TypeSupport<sensor_msgs_msg_dds__PointCloud2_>::descriptor(),
                  DDS_FREE_CONTENTS);
  std::memset(&msg, 0, sizeof(msg));
  reserve_string(msg.header.frame_id, kFrameIdCapacity);
  reserve(msg.fields, 4);
  for (std::uint32_t i = 0; i < 4; ++i) {
    // fill_cloud names the fields. Until then the names are 15-byte placeholders, so that a
    // take into this message reuses them for any name up to 15 bytes ("reflectivity").
    reserve_string(msg.fields._buffer[i].name, kFieldNameCapacity);
  }
  msg.fields._length = 0;
  reserve(msg.data, max_points * kPointBytes);
  msg.data._length = 0;
  return true;
}

std::size_t fill_cloud(std::span<const geometry::Point> points, std::int64_t stamp_ns,
                       const char* frame_id, sensor_msgs_msg_dds__PointCloud2_& msg) noexcept {
  from_ns(stamp_ns, msg.header.stamp);
  (void)copy_string(msg.header.frame_id, kFrameIdCapacity, frame_id);
  std::size_t n = 0;
  std::uint32_t n_fields = 0;
  if (msg.fields._maximum >= 4 && msg.fields._buffer != nullptr && msg.data._buffer != nullptr) {
    constexpr std::array<const char*, 4> names = {"x", "y", "z", "intensity"};
    bool named = true;
    for (std::uint32_t i = 0; i < 4; ++i) {
      sensor_msgs_msg_dds__PointField_& field = msg.fields._buffer[i];
      named = named && copy_string(field.name, kFieldNameCapacity, names[i]);
      field.offset = 4 * i;
      field.datatype = point_field::kFloat32;
      field.count = 1;
    }
    if (named) {
      n_fields = 4;
      n = points.size() < msg.data._maximum / kPointBytes ? points.size()
                                                          : msg.data._maximum / kPointBytes;
    }
  }
  static_assert(sizeof(geometry::Point) == kPointBytes);
  if (n > 0) {
    std::memcpy(msg.data._buffer, points.data(), n * kPointBytes);
  }
  msg.fields._length = n_fields;
  msg.height = 1;
  msg.width = static_cast<std::uint32_t>(n);
  msg.is_bigendian = kHostBigEndian;
  msg.point_step = kPointBytes;
  msg.row_step = static_cast<std::uint32_t>(n * kPointBytes);
  msg.data._length = static_cast<std::uint32_t>(n * kPointBytes);
  msg.is_dense = true;
  return n;
}

}  // namespace mixsup::dds
