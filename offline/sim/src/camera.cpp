// Per-pixel ray casting for the front camera. Each primitive's bounds are projected once into
// the image and binned into 32-pixel tiles, so a pixel tests only the primitives that can
// cover it (the LiDAR's azimuth binning in sensor.cpp assumes rays from the LiDAR's origin).

#include "mixsup/sim/camera.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "mixsup/sim/rng.hpp"

namespace mixsup::sim {
namespace {

constexpr int kTile = 32;
constexpr float kMaxRange = 200.0F;
constexpr double kNear = 0.1;

Eigen::Matrix4d homogeneous34(const Eigen::Matrix<double, 3, 4>& m) {
  Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
  h.topRows<3>() = m;
  return h;
}

}  // namespace

Eigen::Matrix4d draw_calib_error(const CalibError& error, std::uint64_t seed) {
  Eigen::Matrix4d e = Eigen::Matrix4d::Identity();
  if (error.translation_cm == 0.0 && error.rotation_deg == 0.0) {
    return e;
  }
  Rng rng(mix_seed(seed, 71));
  const double r = error.rotation_deg * std::numbers::pi / 180.0;
  const double rx = rng.uniform(-r, r);
  const double ry = rng.uniform(-r, r);
  const double rz = rng.uniform(-r, r);
  e.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(rz, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(ry, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rx, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const double t = error.translation_cm / 100.0;
  for (int k = 0; k < 3; ++k) {
    e(k, 3) = rng.uniform(-t, t);
  }
  return e;
}

CameraMaps render_camera(const Scene& scene, const io::Calib& calib, float velo_height, int width,
                         int height, const Eigen::Matrix4d& error) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("render_camera: image size " + std::to_string(width) + " x " +
                                std::to_string(height) + " must be positive");
  }
  // P2 = K [I | K^-1 p4]: camera 2's centre sits at -K^-1 p4 in the rectified frame.
  const Eigen::Matrix3d k = calib.p2.leftCols<3>();
  const Eigen::Matrix3d k_inv = k.inverse();
  const Eigen::Vector3d offset = k_inv * calib.p2.col(3);
  Eigen::Matrix4d r0 = Eigen::Matrix4d::Identity();
  r0.topLeftCorner<3, 3>() = calib.r0_rect;
  // The camera really is where error puts it: world -> its rect frame is E * V.
  const Eigen::Matrix4d velo_to_rect = error * r0 * homogeneous34(calib.tr_velo_to_cam);
  const Eigen::Matrix4d rect_to_velo = velo_to_rect.inverse();
  const Eigen::Vector3d lift(0.0, 0.0, velo_height);
  const Eigen::Vector3d centre =
      (rect_to_velo * Eigen::Vector4d(-offset.x(), -offset.y(), -offset.z(), 1.0)).head<3>() + lift;
  const Eigen::Vector3f origin = centre.cast<float>();

  const int tiles_x = (width + kTile - 1) / kTile;
  const int tiles_y = (height + kTile - 1) / kTile;
  std::vector<std::vector<std::uint32_t>> tiles(static_cast<std::size_t>(tiles_x * tiles_y));
  const Eigen::Matrix<double, 3, 4> to_pixel = calib.p2 * velo_to_rect;
  for (std::uint32_t i = 0; i < scene.primitives.size(); ++i) {
    const Primitive& p = scene.primitives[i];
    double u_lo = 1e30;
    double u_hi = -1e30;
    double v_lo = 1e30;
    double v_hi = -1e30;
    int behind = 0;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1) != 0 ? p.hi.x() : p.lo.x(),
                                   (c & 2) != 0 ? p.hi.y() : p.lo.y(),
                                   (c & 4) != 0 ? p.hi.z() : p.lo.z());
      const Eigen::Vector4d v((corner - lift).homogeneous());
      if ((velo_to_rect.row(2).dot(v)) < kNear) {
        ++behind;
        continue;
      }
      const Eigen::Vector3d h = to_pixel * v;
      u_lo = std::min(u_lo, h.x() / h.z());
      u_hi = std::max(u_hi, h.x() / h.z());
      v_lo = std::min(v_lo, h.y() / h.z());
      v_hi = std::max(v_hi, h.y() / h.z());
    }
    if (behind == 8) {
      continue;
    }
    if (behind > 0) {  // straddles the camera plane: it may cover any pixel
      u_lo = v_lo = -1e30;
      u_hi = v_hi = 1e30;
    }
    const auto clamp_tile = [](double x, int n) {
      return static_cast<int>(std::clamp(std::floor((x + 0.5) / kTile), 0.0, n - 1.0));
    };
    if (u_hi < -0.5 || v_hi < -0.5 || u_lo > width - 0.5 || v_lo > height - 0.5) {
      continue;
    }
    for (int ty = clamp_tile(v_lo, tiles_y); ty <= clamp_tile(v_hi, tiles_y); ++ty) {
      for (int tx = clamp_tile(u_lo, tiles_x); tx <= clamp_tile(u_hi, tiles_x); ++tx) {
        tiles[static_cast<std::size_t>(ty * tiles_x + tx)].push_back(i);
      }
    }
  }

  CameraMaps m;
  m.width = width;
  m.height = height;
  const auto n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  m.instance.assign(n, -1);
  m.cls.assign(n, io::PointClass::unknown);
  m.range.assign(n, kNoHit);
  m.primitive.assign(n, -1);
  const Eigen::Matrix3d to_world = rect_to_velo.topLeftCorner<3, 3>() * k_inv;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3f d = (to_world * Eigen::Vector3d(u, v, 1.0)).normalized().cast<float>();
      const GroundHit g = intersect_ground(scene.ground, origin, d, kMaxRange);
      float best = scene.ground.enabled ? g.t : kNoHit;
      std::int32_t prim = -1;
      for (const std::uint32_t i :
           tiles[static_cast<std::size_t>((v / kTile) * tiles_x + u / kTile)]) {
        const float t = intersect(scene.primitives[i], origin, d, 1e-4F, best);
        if (t < best) {
          best = t;
          prim = static_cast<std::int32_t>(i);
        }
      }
      const std::size_t px = static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
                             static_cast<std::size_t>(u);
      if (!(best < kMaxRange)) {
        continue;
      }
      m.range[px] = best;
      m.primitive[px] = prim;
      if (prim >= 0) {
        const Primitive& p = scene.primitives[static_cast<std::size_t>(prim)];
        m.instance[px] = p.instance;
        m.cls[px] = p.point_class;
      } else {
        m.cls[px] = io::PointClass::ground;
      }
    }
  }
  return m;
}

}  // namespace mixsup::sim
