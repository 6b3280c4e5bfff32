#include "mixsup/kitti/dataset.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <system_error>
#include <unordered_map>

#include "mixsup/geometry/points_in_box.hpp"
#include "mixsup/io/difficulty.hpp"
#include "mixsup/kitti/calib.hpp"
#include "mixsup/kitti/difficulty.hpp"
#include "mixsup/kitti/format_error.hpp"
#include "mixsup/kitti/label.hpp"
#include "mixsup/kitti/velodyne.hpp"

#include "text.hpp"

namespace mixsup::kitti {
namespace {

constexpr std::size_t kPointLabelBytes = 5;  // int32 instance + uint8 class

namespace fs = std::filesystem;

struct Paths {
  fs::path velodyne;
  fs::path calib;
  fs::path label;
  fs::path point_labels;
};

Paths paths_of(const fs::path& dir, const std::string& id) {
  if (id.empty() || id.find('/') != std::string::npos || id == "." || id == "..") {
    throw std::invalid_argument("bad frame id '" + id + "': it must be a plain file stem");
  }
  return {dir / "velodyne" / (id + ".bin"), dir / "calib" / (id + ".txt"),
          dir / "label_2" / (id + ".txt"), dir / "point_labels" / (id + ".bin")};
}

bool has_rows(const fs::path& label_file) {
  const std::string text = detail::read_text(label_file);
  return std::any_of(text.begin(), text.end(),
                     [](char c) { return c != ' ' && c != '\t' && c != '\r' && c != '\n'; });
}

void make_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw FileError(dir, "cannot create directory: " + ec.message());
  }
}

}  // namespace

std::vector<std::string> list_frames(const fs::path& dir) {
  const fs::path velodyne = dir / "velodyne";
  std::error_code ec;
  if (!fs::is_directory(velodyne, ec)) {
    throw FileError(velodyne, "not a directory: a KITTI-layout data set has DIR/velodyne/*.bin");
  }
  std::vector<std::string> ids;
  for (fs::directory_iterator it(velodyne, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    if (p.extension() == ".bin" && it->is_regular_file()) {
      ids.push_back(p.stem().string());
    }
  }
  if (ec) {
    throw FileError(velodyne, "cannot list directory: " + ec.message());
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

io::Frame read_frame(const fs::path& dir, const std::string& id) {
  const Paths p = paths_of(dir, id);
  io::Frame frame;
  frame.id = id;
  frame.points = read_velodyne(p.velodyne);
  if (fs::exists(p.calib)) {
    frame.calib = read_calib_file(p.calib).calib();
  }
  if (fs::exists(p.label)) {
    if (frame.calib) {
      frame.objects = read_label_file(p.label, *frame.calib);
    } else if (has_rows(p.label)) {
      throw FileError(p.label,
                      "labels need the calibration " + p.calib.string() + ", which does not exist");
    }
  }
  if (fs::exists(p.point_labels)) {
    PointLabels labels = read_point_labels(p.point_labels);
    if (labels.instance.size() != frame.points.size()) {
      throw FormatError(p.point_labels, "holds " + std::to_string(labels.instance.size()) +
                                            " points but " + p.velodyne.string() + " holds " +
                                            std::to_string(frame.points.size()));
    }
    for (std::size_t i = 0; i < labels.instance.size(); ++i) {
      if (labels.instance[i] >= static_cast<std::int32_t>(frame.objects.size())) {
        throw FormatError(p.point_labels, "point " + std::to_string(i) + " names label row " +
                                              std::to_string(labels.instance[i]) + " but " +
                                              p.label.string() + " has " +
                                              std::to_string(frame.objects.size()) + " rows");
      }
    }
    frame.instance = std::move(labels.instance);
    frame.point_class = std::move(labels.point_class);
    for (std::size_t k = 0; k < frame.objects.size(); ++k) {
      frame.objects[k].instance_id = static_cast<std::int32_t>(k);
    }
  }
  count_points(frame);
  // Point labels mark a synthetic frame: its 360-degree objects follow the synthetic rule, the
  // camera-bound KITTI rule would call everything behind the car unknown.
  const bool synthetic = frame.has_point_labels();
  for (io::Object& o : frame.objects) {
    o.difficulty = synthetic ? io::synthetic_difficulty(std::hypot(o.box.x, o.box.y), o.occlusion,
                                                        o.num_points)
                             : kitti_difficulty(o);
  }
  return frame;
}

void write_frame(const fs::path& dir, const io::Frame& frame) {
  const Paths p = paths_of(dir, frame.id);
  if (!frame.objects.empty() && !frame.calib) {
    throw std::invalid_argument("frame '" + frame.id +
                                "' has objects but no calib: label_2 rows need one");
  }
  // Checked before anything is written, so a refused frame leaves no partial files.
  std::unordered_map<std::int32_t, std::int32_t> row_of;
  for (std::size_t k = 0; frame.has_point_labels() && k < frame.objects.size(); ++k) {
    const std::int32_t inst = frame.objects[k].instance_id;
    if (inst >= 0 && !row_of.emplace(inst, static_cast<std::int32_t>(k)).second) {
      throw std::invalid_argument("frame '" + frame.id + "': objects share instance id " +
                                  std::to_string(inst));
    }
  }
  make_dir(p.velodyne.parent_path());
  write_velodyne(p.velodyne, frame.points);
  if (frame.calib) {
    make_dir(p.calib.parent_path());
    write_calib_file(p.calib, CalibFile::from(*frame.calib));
    make_dir(p.label.parent_path());
    write_label_file(p.label, frame.objects, *frame.calib);
  }
  if (frame.has_point_labels()) {
    PointLabels labels;
    labels.instance.reserve(frame.instance.size());
    for (const std::int32_t inst : frame.instance) {
      const auto it = row_of.find(inst);
      labels.instance.push_back(it == row_of.end() ? -1 : it->second);
    }
    labels.point_class = frame.point_class;
    make_dir(p.point_labels.parent_path());
    write_point_labels(p.point_labels, labels);
  }
}

PointLabels read_point_labels(const fs::path& file) {
  const std::string bytes = detail::read_text(file);
  if (bytes.size() % kPointLabelBytes != 0) {
    throw FormatError(file, "size " + std::to_string(bytes.size()) +
                                " bytes is not a multiple of 5 (int32 instance, uint8 class "
                                "per point)");
  }
  const std::size_t n = bytes.size() / kPointLabelBytes;
  PointLabels out;
  out.instance.resize(n);
  out.point_class.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + i * kPointLabelBytes);
    const std::uint32_t u =
        static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8U) |
        (static_cast<std::uint32_t>(b[2]) << 16U) | (static_cast<std::uint32_t>(b[3]) << 24U);
    const auto inst = static_cast<std::int32_t>(u);
    if (inst < -1) {
      throw FormatError(file, "point " + std::to_string(i) + ": instance " + std::to_string(inst) +
                                  " (must be -1 or a label row)");
    }
    if (b[4] >= io::kNumPointClasses) {
      throw FormatError(file, "point " + std::to_string(i) + ": class " + std::to_string(b[4]) +
                                  " (must be below " + std::to_string(io::kNumPointClasses) + ")");
    }
    out.instance[i] = inst;
    out.point_class[i] = static_cast<io::PointClass>(b[4]);
  }
  return out;
}

void write_point_labels(const fs::path& file, const PointLabels& labels) {
  if (labels.instance.size() != labels.point_class.size()) {
    throw std::invalid_argument("point labels: " + std::to_string(labels.instance.size()) +
                                " instances but " + std::to_string(labels.point_class.size()) +
                                " classes");
  }
  std::string bytes(labels.instance.size() * kPointLabelBytes, '\0');
  for (std::size_t i = 0; i < labels.instance.size(); ++i) {
    const auto u = static_cast<std::uint32_t>(labels.instance[i]);
    char* b = bytes.data() + i * kPointLabelBytes;
    for (std::size_t k = 0; k < 4; ++k) {
      b[k] = static_cast<char>((u >> (8U * k)) & 0xFFU);
    }
    b[4] = static_cast<char>(static_cast<std::uint8_t>(labels.point_class[i]));
  }
  detail::write_text(file, bytes);
}

void count_points(io::Frame& frame) {
  for (io::Object& o : frame.objects) {
    o.num_points = 0;
  }
  if (frame.has_point_labels()) {
    std::unordered_map<std::int32_t, std::size_t> index_of;
    for (std::size_t k = 0; k < frame.objects.size(); ++k) {
      if (frame.objects[k].type != io::ObjectType::dont_care && frame.objects[k].instance_id >= 0) {
        index_of.emplace(frame.objects[k].instance_id, k);
      }
    }
    for (const std::int32_t inst : frame.instance) {
      if (const auto it = index_of.find(inst); it != index_of.end()) {
        ++frame.objects[it->second].num_points;
      }
    }
    return;
  }
  std::vector<geometry::Box> boxes;
  std::vector<std::size_t> index;
  for (std::size_t k = 0; k < frame.objects.size(); ++k) {
    if (frame.objects[k].type != io::ObjectType::dont_care) {
      boxes.push_back(frame.objects[k].box);
      index.push_back(k);
    }
  }
  std::vector<std::int32_t> counts(boxes.size());
  // The spans are sized here, so the status can only be ok.
  (void)geometry::count_points_in_boxes(frame.points, boxes, geometry::Region::box3d, 0.0F, counts);
  for (std::size_t j = 0; j < index.size(); ++j) {
    frame.objects[index[j]].num_points = counts[j];
  }
}

}  // namespace mixsup::kitti
