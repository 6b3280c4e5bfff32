#pragma once
// The point layouts real drivers publish, as PointCloud2 messages of one scene, for the tests
// that check every layout reads as the same points (and gives the same detections) after the
// documented intensity conversion (io/dds/README.md, "Intensity"). Field lists from the
// drivers' public sources:
//   Autoware PointXYZIRC       x y z FLOAT32 @0 4 8, intensity UINT8 @12, return_type UINT8 @13,
//                              channel UINT16 @14; point_step 16
//   Autoware PointXYZIRCAEDT   PointXYZIRC + azimuth, elevation, distance FLOAT32 @16 20 24,
//                              time_stamp UINT32 @28; point_step 32
//   Velodyne (PCL struct)      x y z @0 4 8, 4 bytes pad, intensity FLOAT32 0..255 @16,
//                              ring UINT16 @20, time FLOAT32 @24; point_step 32
//   Velodyne (ROS 2 packed)    x y z intensity FLOAT32 @0 4 8 12, ring UINT16 @16, time FLOAT32
//                              @18 (unaligned); point_step 22
//   Ouster (ouster-ros)        x y z @0 4 8, pad, intensity FLOAT32 (photons) @16, t UINT32 @20,
//                              reflectivity UINT16 @24, ring UINT16 @26, ambient UINT16 @28,
//                              range UINT32 @32; point_step 48 (EIGEN_ALIGN16)
//   Ouster, older ring UINT8   the same with ring UINT8 @26
//   PCL PointXYZI              x y z @0 4 8, 4 bytes pad, intensity FLOAT32 @16; point_step 32

#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "mixsup/dds/point_cloud.hpp"

#include "cloud_builder.hpp"

namespace mixsup::dds::testing {

// One point of the scene: a position and a reflectance code k in 0..255; the model's
// reflectance is k * (1 / 255), what a UINT8 255-scale field converts to.
struct ScenePoint {
  float x, y, z;
  std::uint8_t k;
};

inline float reflectance(std::uint8_t k) {
  return static_cast<float>(k) * (1.0F / 255.0F);
}

struct DriverLayout {
  std::string name;
  std::vector<FieldSpec> fields;
  std::uint32_t point_step;
  // Writes one point at base in the given byte order.
  std::function<void(std::uint8_t* base, const ScenePoint& p, std::uint32_t index, bool big)> write;
  IntensityOptions options;  // what the node's config says for this driver
  float tolerance = 0.0F;    // on the converted intensity (0: bit-identical)
};

inline void write_xyz(std::uint8_t* base, const ScenePoint& p, bool big) {
  store_value(base + 0, p.x, big);
  store_value(base + 4, p.y, big);
  store_value(base + 8, p.z, big);
}

inline std::vector<DriverLayout> driver_layouts() {
  using namespace point_field;
  std::vector<DriverLayout> out;
  // The reference: mixsup's own layout, float reflectance.
  out.push_back(
      {"float reference",
       {{"x", 0, kFloat32}, {"y", 4, kFloat32}, {"z", 8, kFloat32}, {"intensity", 12, kFloat32}},
       16,
       [](std::uint8_t* b, const ScenePoint& p, std::uint32_t, bool big) {
         write_xyz(b, p, big);
         store_value(b + 12, reflectance(p.k), big);
       },
       {}});
  out.push_back({"Autoware PointXYZIRC",
                 {{"x", 0, kFloat32},
                  {"y", 4, kFloat32},
                  {"z", 8, kFloat32},
                  {"intensity", 12, kUint8},
                  {"return_type", 13, kUint8},
                  {"channel", 14, kUint16}},
                 16,
                 [](std::uint8_t* b, const ScenePoint& p, std::uint32_t i, bool big) {
                   write_xyz(b, p, big);
                   store_value(b + 12, p.k, big);
                   store_value(b + 13, static_cast<std::uint8_t>(i % 3), big);
                   store_value(b + 14, static_cast<std::uint16_t>(i % 128), big);
                 },
                 {}});
  out.push_back({"Autoware PointXYZIRCAEDT",
                 {{"x", 0, kFloat32},
                  {"y", 4, kFloat32},
                  {"z", 8, kFloat32},
                  {"intensity", 12, kUint8},
                  {"return_type", 13, kUint8},
                  {"channel", 14, kUint16},
                  {"azimuth", 16, kFloat32},
                  {"elevation", 20, kFloat32},
                  {"distance", 24, kFloat32},
                  {"time_stamp", 28, kUint32}},
                 32,
                 [](std::uint8_t* b, const ScenePoint& p, std::uint32_t i, bool big) {
                   write_xyz(b, p, big);
                   store_value(b + 12, p.k, big);
                   store_value(b + 13, std::uint8_t{1}, big);
                   store_value(b + 14, static_cast<std::uint16_t>(i % 128), big);
                   store_value(b + 16, 0.5F * p.x, big);
                   store_value(b + 20, 0.25F * p.z, big);
                   store_value(b + 24, p.x + p.y, big);
                   store_value(b + 28, i * 1000U, big);
                 },
                 {}});
  out.push_back({"Velodyne PointXYZIRT (PCL struct)",
                 {{"x", 0, kFloat32},
                  {"y", 4, kFloat32},
                  {"z", 8, kFloat32},
                  {"intensity", 16, kFloat32},
                  {"ring", 20, kUint16},
                  {"time", 24, kFloat32}},
                 32,
                 [](std::uint8_t* b, const ScenePoint& p, std::uint32_t i, bool big) {
                   write_xyz(b, p, big);
                   store_value(b + 16, static_cast<float>(p.k), big);  // 0..255 float
                   store_value(b + 20, static_cast<std::uint16_t>(i % 32), big);
                   store_value(b + 24, 1e-5F * static_cast<float>(i), big);
                 },
                 {.scale = 1.0F / 255.0F}});
  out.push_back({"Velodyne (ROS 2 packed)",
                 {{"x", 0, kFloat32},
                  {"y", 4, kFloat32},
                  {"z", 8, kFloat32},
                  {"intensity", 12, kFloat32},
                  {"ring", 16, kUint16},
                  {"time", 18, kFloat32}},
                 22,
                 [](std::uint8_t* b, const ScenePoint& p, std::uint32_t i, bool big) {
                   write_xyz(b, p, big);
                   store_value(b + 12, static_cast<float>(p.k), big);
                   store_value(b + 16, static_cast<std::uint16_t>(i % 32), big);
                   store_value(b + 18, 1e-5F * static_cast<float>(i), big);
                 },
                 {.scale = 1.0F / 255.0F}});
  for (const std::uint8_t ring_type : {kUint16, kUint8}) {
    auto write = [ring_type](std::uint8_t* b, const ScenePoint& p, std::uint32_t i, bool big) {
      write_xyz(b, p, big);
      store_value(b + 16, 40.0F * static_cast<float>(p.k), big);  // signal photons
      store_value(b + 20, i * 97U, big);
      // Reflectivity 0..65535 with 65535 = the top of the scale: k * 257.
      store_value(b + 24, static_cast<std::uint16_t>(p.k * 257U), big);
      if (ring_type == kUint16) {
        store_value(b + 26, static_cast<std::uint16_t>(i % 128), big);
      } else {
        store_value(b + 26, static_cast<std::uint8_t>(i % 128), big);
      }
      store_value(b + 28, static_cast<std::uint16_t>(i % 700), big);
      store_value(b + 32, i * 13U, big);
    };
    out.push_back({ring_type == kUint16 ? "Ouster (ring UINT16)" : "Ouster (ring UINT8)",
                   {{"x", 0, kFloat32},
                    {"y", 4, kFloat32},
                    {"z", 8, kFloat32},
                    {"intensity", 16, kFloat32},
                    {"t", 20, kUint32},
                    {"reflectivity", 24, kUint16},
                    {"ring", 26, ring_type},
                    {"ambient", 28, kUint16},
                    {"range", 32, kUint32}},
                   48,
                   write,
                   {.field = "reflectivity"},
                   // k * 257 * (1 / 65535) and k * (1 / 255) differ in the last bits.
                   1e-6F});
  }
  out.push_back(
      {"PCL PointXYZI",
       {{"x", 0, kFloat32}, {"y", 4, kFloat32}, {"z", 8, kFloat32}, {"intensity", 16, kFloat32}},
       32,
       [](std::uint8_t* b, const ScenePoint& p, std::uint32_t, bool big) {
         write_xyz(b, p, big);
         store_value(b + 16, reflectance(p.k), big);
       },
       {}});
  return out;
}

// The scene in `layout`, one row, in the given byte order; padding bytes are 0xCD (not zero,
// so a read of padding would show).
inline void make_driver_cloud(PointCloud2Msg& msg, const DriverLayout& layout,
                              const std::vector<ScenePoint>& scene, bool big_endian) {
  set_fields(msg, layout.fields);
  const auto n = static_cast<std::uint32_t>(scene.size());
  msg.height = 1;
  msg.width = n;
  msg.point_step = layout.point_step;
  msg.row_step = layout.point_step * n;
  msg.is_bigendian = big_endian;
  msg.is_dense = true;
  set_data_size(msg, msg.row_step);
  if (n != 0) {
    std::memset(msg.data._buffer, 0xCD, msg.row_step);
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    layout.write(msg.data._buffer + std::size_t{i} * layout.point_step, scene[i], i, big_endian);
  }
}

}  // namespace mixsup::dds::testing
