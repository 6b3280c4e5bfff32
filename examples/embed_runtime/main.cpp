// Runs frozen mixsup weights on one LiDAR frame through the fixed-memory pipeline and prints the
// detections: the smallest program that embeds mixsup's runtime from an installed package.
// Usage: embed_runtime WEIGHTS FRAME.bin   (a KITTI velodyne file: float32 x y z intensity, as
//        `mixsup sim` writes them)

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mixsup/model/detector_file.hpp"
#include "mixsup/runtime/pipeline.hpp"

namespace {

namespace rt = mixsup::runtime;
using mixsup::geometry::Point;

bool read_kitti_bin(const std::string& path, std::vector<Point>& points) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    return false;
  }
  const std::streamoff bytes = in.tellg();
  if (bytes < 0 || bytes % static_cast<std::streamoff>(sizeof(Point)) != 0) {
    return false;
  }
  points.resize(static_cast<std::size_t>(bytes) / sizeof(Point));
  in.seekg(0);
  return static_cast<bool>(in.read(reinterpret_cast<char*>(points.data()), bytes));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::strcmp(argv[1], "--help") == 0) {
    std::printf("usage: embed_runtime WEIGHTS FRAME.bin\n");
    return 0;
  }
  if (argc != 3) {
    std::fprintf(stderr, "usage: embed_runtime WEIGHTS FRAME.bin\n");
    return 2;
  }
  std::vector<Point> points;
  if (!read_kitti_bin(argv[2], points)) {
    std::fprintf(stderr, "embed_runtime: cannot read %s as float32 x y z intensity\n", argv[2]);
    return 1;
  }

  mixsup::model::FrozenDetector model;
  if (const mixsup::weights::Error e = mixsup::model::load_frozen_detector(argv[1], model);
      !e.ok()) {
    std::fprintf(stderr, "embed_runtime: cannot load weights: %s\n", e.message().c_str());
    return 1;
  }
  std::unique_ptr<rt::Pipeline> pipeline;
  if (const rt::StartError e =
          rt::Pipeline::create(std::move(model), rt::PipelineConfig{}, pipeline);
      !e.ok()) {
    std::fprintf(stderr, "embed_runtime: %s\n", e.message.c_str());
    return 1;
  }
  // No worker thread: process_one runs the frame on this one, as a test or a tool would.
  rt::DetectionSlot out;
  if (pipeline->submit_points(points, 1) != rt::Status::ok ||
      pipeline->process_one() != rt::Status::ok ||
      pipeline->take_detections(out) != rt::Status::ok) {
    std::fprintf(stderr, "embed_runtime: the frame did not go through the pipeline\n");
    return 1;
  }
  static constexpr const char* kClass[] = {"car", "pedestrian", "cyclist"};
  std::printf("%zu points -> %zu detections\n", points.size(), out.items().size());
  for (const rt::Detection& d : out.items()) {
    const bool known = d.cls >= 0 && d.cls < 3;
    std::printf(
        "%-10s score %.3f  x %6.2f y %6.2f z %5.2f  l %4.2f w %4.2f h %4.2f yaw %5.2f\n",
        known ? kClass[d.cls] : "?", static_cast<double>(d.score), static_cast<double>(d.box.x),
        static_cast<double>(d.box.y), static_cast<double>(d.box.z), static_cast<double>(d.box.l),
        static_cast<double>(d.box.w), static_cast<double>(d.box.h), static_cast<double>(d.box.yaw));
  }
  return pipeline->release_detections(out) == rt::Status::ok ? 0 : 1;
}
