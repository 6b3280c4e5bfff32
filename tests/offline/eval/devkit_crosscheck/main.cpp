// eval_devkit_crosscheck SCENE kitti|synthetic: evaluates a scene written by devkit_port.py
// and prints "Class Metric level R40 R11 num_gt num_thresholds" per curve, for run.py.

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/eval/evaluate.hpp"

namespace {

using mixsup::io::Object;

// Lines: "F" starts a frame; "G type x y z l w h difficulty occlusion truncation x1 y1 x2 y2"
// is a label row; "D type x y z l w h score x1 y1 x2 y2" a detection.
void read_scene(const char* path, std::vector<std::vector<Object>>& gt,
                std::vector<std::vector<Object>>& det) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(std::string("cannot open ") + path);
  }
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string tag;
    std::string type;
    ss >> tag;
    if (tag == "F") {
      gt.emplace_back();
      det.emplace_back();
      continue;
    }
    ss >> type;
    const auto t = mixsup::io::parse_object_type(type);
    if (!t || gt.empty()) {
      throw std::runtime_error("bad line: " + line);
    }
    Object o;
    o.type = *t;
    ss >> o.box.x >> o.box.y >> o.box.z >> o.box.l >> o.box.w >> o.box.h;
    o.box.yaw = 0.0F;
    if (tag == "G") {
      int d = 0;
      ss >> d >> o.occlusion >> o.truncation;
      o.difficulty = static_cast<mixsup::io::Difficulty>(d);
    } else {
      ss >> o.score;
    }
    for (float& v : o.bbox2d) {
      ss >> v;
    }
    (tag == "G" ? gt : det).back().push_back(o);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SCENE kitti|synthetic\n", argv[0]);
    return 2;
  }
  try {
    std::vector<std::vector<Object>> gt;
    std::vector<std::vector<Object>> det;
    read_scene(argv[1], gt, det);
    const bool kitti = std::string(argv[2]) == "kitti";
    using mixsup::eval::EvalConfig;
    const auto r = mixsup::eval::evaluate(std::span<const std::vector<Object>>(gt),
                                          std::span<const std::vector<Object>>(det),
                                          kitti ? EvalConfig::kitti() : EvalConfig::synthetic());
    for (const auto& c : r.classes) {
      for (std::size_t m = 0; m < c.curves.size(); ++m) {
        for (std::size_t l = 0; l < c.curves[m].size(); ++l) {
          const auto& cv = c.curves[m][l];
          std::printf("%s %s %zu %.10f %.10f %zu %zu\n",
                      std::string(mixsup::io::name(c.cls)).c_str(), m == 0 ? "3D" : "BEV", l,
                      cv.ap_r40, cv.ap_r11, cv.num_gt, cv.thresholds.size());
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "eval_devkit_crosscheck: %s\n", e.what());
    return 1;
  }
  return 0;
}
