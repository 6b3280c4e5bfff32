#pragma once
// label_2/*.txt rows and their boxes in the LiDAR frame. A row is
//   type truncated occluded alpha left top right bottom h w l x y z rotation_y [score]
// with (x, y, z) the bottom centre of the box in the rectified camera frame. In the LiDAR frame
// (docs/design.md "Contracts"):
//   centre = rect_to_velo(x, y, z) + (0, 0, h / 2),  (l, w, h) unchanged,
//   yaw    = normalize_yaw(-rotation_y - pi / 2).

#include <filesystem>
#include <span>
#include <vector>

#include "mixsup/geometry/box.hpp"
#include "mixsup/io/frame.hpp"

namespace mixsup::kitti {

// A row's 3-D fields. Positions and angle in double, so a box written from the LiDAR frame
// reads back to the same floats.
struct CameraBox {
  double x = 0.0;  // bottom centre, rectified camera frame
  double y = 0.0;
  double z = 0.0;
  float h = 0.0F;
  float w = 0.0F;
  float l = 0.0F;
  double rotation_y = 0.0;  // about the camera's y axis (down), in [-pi, pi]
};

[[nodiscard]] geometry::Box camera_to_lidar(const CameraBox& camera, const io::Calib& calib);
[[nodiscard]] CameraBox lidar_to_camera(const geometry::Box& box, const io::Calib& calib);

// Reads every row (DontCare included: its 2-D fields kept, its box left zero) with the box in
// the LiDAR frame and the 2-D fields as written. num_points and difficulty are left for the
// caller (read_frame fills them). Blank lines are skipped. Throws FormatError naming the file
// and line for a wrong column count, an unknown type, a bad number or a non-positive size.
[[nodiscard]] std::vector<io::Object> read_label_file(const std::filesystem::path& file,
                                                      const io::Calib& calib);

struct LabelWriteOptions {
  bool with_score = false;  // the 16th column, for detections; ground truth has 15
};

// The exact inverse of read_label_file: reading the written file gives bit-identical boxes and
// 2-D fields. Each number is written in the shortest form that reads back exactly, so rows that
// came from a KITTI file keep their short spelling. DontCare rows get KITTI's placeholder 3-D
// fields (-1 -1 -1 -1000 -1000 -1000 -10).
void write_label_file(const std::filesystem::path& file, std::span<const io::Object> objects,
                      const io::Calib& calib, LabelWriteOptions options = {});

}  // namespace mixsup::kitti
