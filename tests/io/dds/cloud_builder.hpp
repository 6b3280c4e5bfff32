#pragma once
// Hand-made PointCloud2 messages for the tests: any field layout, either byte order, padding,
// and a data buffer of exactly the declared length (so AddressSanitizer sees every overread).

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "mixsup/dds/point_cloud.hpp"
#include "mixsup/dds/sample.hpp"

namespace mixsup::dds::testing {

struct FieldSpec {
  std::string name;
  std::uint32_t offset;
  std::uint8_t datatype;
  std::uint32_t count = 1;
};

inline void set_fields(PointCloud2Msg& msg, const std::vector<FieldSpec>& fields) {
  reserve(msg.fields, static_cast<std::uint32_t>(fields.size() == 0 ? 1 : fields.size()));
  for (std::size_t i = 0; i < fields.size(); ++i) {
    PointFieldMsg& f = msg.fields._buffer[i];
    dds_free(f.name);
    f.name = dds_string_dup(fields[i].name.c_str());
    f.offset = fields[i].offset;
    f.datatype = fields[i].datatype;
    f.count = fields[i].count;
  }
  msg.fields._length = static_cast<std::uint32_t>(fields.size());
}

// Replaces the data with exactly `bytes` zero bytes.
inline void set_data_size(PointCloud2Msg& msg, std::uint32_t bytes) {
  dds_free(msg.data._buffer);
  msg.data._buffer = bytes == 0 ? nullptr : static_cast<std::uint8_t*>(dds_alloc(bytes));
  if (bytes != 0) {
    std::memset(msg.data._buffer, 0, bytes);
  }
  msg.data._maximum = bytes;
  msg.data._length = bytes;
  msg.data._release = true;
}

inline bool host_big_endian() {
  const std::uint16_t one = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

// Stores the size-byte value at src into dst in the given byte order.
inline void store(std::uint8_t* dst, const void* src, std::size_t size, bool big_endian) {
  std::memcpy(dst, src, size);
  if (big_endian != host_big_endian()) {
    for (std::size_t i = 0; i < size / 2; ++i) {
      std::swap(dst[i], dst[size - 1 - i]);
    }
  }
}

template <class T>
void store_value(std::uint8_t* dst, T value, bool big_endian) {
  store(dst, &value, sizeof(T), big_endian);
}

// The standard mixsup layout (x, y, z, intensity FLOAT32 at 0, 4, 8, 12; step 16), one row.
inline void make_standard_cloud(PointCloud2Msg& msg, const std::vector<geometry::Point>& points) {
  set_fields(msg, {{"x", 0, point_field::kFloat32},
                   {"y", 4, point_field::kFloat32},
                   {"z", 8, point_field::kFloat32},
                   {"intensity", 12, point_field::kFloat32}});
  const auto n = static_cast<std::uint32_t>(points.size());
  msg.height = 1;
  msg.width = n;
  msg.point_step = 16;
  msg.row_step = 16 * n;
  msg.is_bigendian = host_big_endian();
  msg.is_dense = true;
  set_data_size(msg, 16 * n);
  if (n != 0) {
    std::memcpy(msg.data._buffer, points.data(), 16 * std::size_t{n});
  }
}

}  // namespace mixsup::dds::testing
