#pragma once
// calib/*.txt of the KITTI object benchmark and the geometry it defines: the LiDAR ("velo")
// frame, the rectified camera frame ("rect": x right, y down, z forward) and camera 2's image.
//   rect  = R0_rect * Tr_velo_to_cam * [velo; 1]
//   pixel = P2 * [rect; 1], divided by its third component

#include <array>
#include <filesystem>
#include <optional>

#include <Eigen/Core>

#include "mixsup/io/frame.hpp"

namespace mixsup::kitti {

using Matrix34 = Eigen::Matrix<double, 3, 4>;

// Everything a calib file holds. P2, R0_rect and Tr_velo_to_cam are required; the others are
// kept when present so a read file writes back unchanged.
struct CalibFile {
  std::array<std::optional<Matrix34>, 4> p;  // P0..P3; p[2] is always set after reading
  Eigen::Matrix3d r0_rect = Eigen::Matrix3d::Identity();
  Matrix34 tr_velo_to_cam = Matrix34::Zero();
  std::optional<Matrix34> tr_imu_to_velo;

  [[nodiscard]] io::Calib calib() const;
  // A file for a frame that knows only camera 2 (synthetic data): P0, P1 and P3 are copies of
  // P2, so readers that pick P2 by line number (the third line) still find it.
  [[nodiscard]] static CalibFile from(const io::Calib& calib);
};

// Keys: P0..P3 (12 values), R0_rect (9), Tr_velo_to_cam (12), Tr_imu_to_velo (12); the KITTI
// tracking spellings R_rect, Tr_velo_cam and Tr_imu_velo are accepted too. Other keys are
// ignored. Throws FormatError naming the file (and line) on a missing required key, a repeated
// key, a wrong number of values or a bad number.
[[nodiscard]] CalibFile read_calib_file(const std::filesystem::path& file);
// Writes the keys that are present in the order above, each number in the shortest form that
// reads back to the same double.
void write_calib_file(const std::filesystem::path& file, const CalibFile& calib);

// 4x4 homogeneous transforms between the LiDAR and the rectified camera frame.
[[nodiscard]] Eigen::Matrix4d velo_to_rect_matrix(const io::Calib& calib);
[[nodiscard]] Eigen::Matrix4d rect_to_velo_matrix(const io::Calib& calib);
[[nodiscard]] Eigen::Vector3d velo_to_rect(const io::Calib& calib, const Eigen::Vector3d& velo);
[[nodiscard]] Eigen::Vector3d rect_to_velo(const io::Calib& calib, const Eigen::Vector3d& rect);

// Pixel (u, v) of a point in the rectified camera frame; meaningless for rect.z() <= 0.
[[nodiscard]] Eigen::Vector2d project_to_image(const io::Calib& calib, const Eigen::Vector3d& rect);

}  // namespace mixsup::kitti
