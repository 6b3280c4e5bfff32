#include "mixsup/kitti/image.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <utility>

#include <Eigen/Core>

#include "mixsup/kitti/calib.hpp"
#include "mixsup/kitti/label.hpp"

namespace mixsup::kitti {
namespace {

// Closer than this to the camera plane a projection explodes; cut edges there instead.
constexpr double kNearPlane = 0.1;

std::array<Eigen::Vector3d, 8> corners_rect(const geometry::Box& b, const Eigen::Matrix4d& m) {
  const double c = std::cos(static_cast<double>(b.yaw));
  const double s = std::sin(static_cast<double>(b.yaw));
  const double hl = 0.5 * b.l;
  const double hw = 0.5 * b.w;
  const double hh = 0.5 * b.h;
  // geometry::corners_3d order: bottom face counter-clockwise from front-left, then the top.
  constexpr std::array<std::pair<double, double>, 4> kSigns{{{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}};
  std::array<Eigen::Vector3d, 8> out;
  for (std::size_t i = 0; i < 8; ++i) {
    const auto [su, sv] = kSigns[i % 4];
    const double u = su * hl;
    const double v = sv * hw;
    const Eigen::Vector4d p(b.x + c * u - s * v, b.y + s * u + c * v, b.z + (i < 4 ? -hh : hh),
                            1.0);
    out[i] = (m * p).head<3>();
  }
  return out;
}

}  // namespace

ImageBox project_box(const geometry::Box& box, const io::Calib& calib, ImageSize size) {
  const std::array<Eigen::Vector3d, 8> c = corners_rect(box, velo_to_rect_matrix(calib));
  constexpr std::array<std::pair<int, int>, 12> kEdges{{{0, 1},
                                                        {1, 2},
                                                        {2, 3},
                                                        {3, 0},
                                                        {4, 5},
                                                        {5, 6},
                                                        {6, 7},
                                                        {7, 4},
                                                        {0, 4},
                                                        {1, 5},
                                                        {2, 6},
                                                        {3, 7}}};
  double u_min = std::numeric_limits<double>::infinity();
  double v_min = u_min;
  double u_max = -u_min;
  double v_max = -u_min;
  bool any = false;
  const auto add = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d px = project_to_image(calib, p);
    u_min = std::min(u_min, px.x());
    u_max = std::max(u_max, px.x());
    v_min = std::min(v_min, px.y());
    v_max = std::max(v_max, px.y());
    any = true;
  };
  // Every point of the visible part of a convex solid lies between points of its cut edges, so
  // their projections bound its image.
  for (const auto& [ia, ib] : kEdges) {
    const Eigen::Vector3d& a = c[static_cast<std::size_t>(ia)];
    const Eigen::Vector3d& b = c[static_cast<std::size_t>(ib)];
    const bool a_in = a.z() >= kNearPlane;
    const bool b_in = b.z() >= kNearPlane;
    if (a_in) {
      add(a);
    }
    if (b_in) {
      add(b);
    }
    if (a_in != b_in) {
      const double t = (kNearPlane - a.z()) / (b.z() - a.z());
      add(a + t * (b - a));
    }
  }
  ImageBox out;
  if (!any) {
    return out;
  }
  const double w_max = static_cast<double>(size.width - 1);
  const double h_max = static_cast<double>(size.height - 1);
  const double l = std::clamp(u_min, 0.0, w_max);
  const double r = std::clamp(u_max, 0.0, w_max);
  const double t = std::clamp(v_min, 0.0, h_max);
  const double b = std::clamp(v_max, 0.0, h_max);
  const double clipped = (r - l) * (b - t);
  const double full = (u_max - u_min) * (v_max - v_min);
  if (!(clipped > 0.0) || !(full > 0.0)) {
    return out;
  }
  out.visible = true;
  out.bbox2d = {static_cast<float>(l), static_cast<float>(t), static_cast<float>(r),
                static_cast<float>(b)};
  out.truncation = static_cast<float>(std::clamp(1.0 - clipped / full, 0.0, 1.0));
  return out;
}

float observation_angle(const geometry::Box& box, const io::Calib& calib) {
  const CameraBox c = lidar_to_camera(box, calib);
  double a = std::remainder(c.rotation_y - std::atan2(c.x, c.z), 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) {
    a += 2.0 * std::numbers::pi;
  }
  return geometry::normalize_yaw(static_cast<float>(a));
}

void fill_image_fields(io::Frame& frame, int image_w, int image_h) {
  if (!frame.calib) {
    throw std::invalid_argument("frame '" + frame.id +
                                "' has no calib: cannot project its objects into the image");
  }
  const ImageSize size{image_w, image_h};
  for (io::Object& o : frame.objects) {
    if (o.type == io::ObjectType::dont_care) {
      continue;
    }
    const ImageBox ib = project_box(o.box, *frame.calib, size);
    o.bbox2d = ib.bbox2d;
    o.truncation = ib.truncation;
    o.alpha = observation_angle(o.box, *frame.calib);
  }
}

}  // namespace mixsup::kitti
