#include "mixsup/autolabel/lift.hpp"

#include <array>
#include <cmath>

#include "mixsup/kitti/calib.hpp"

namespace mixsup::autolabel {

std::vector<std::uint8_t> mask_classes(const MaskImage& masks) {
  // Counts per (mask, class code); 8 codes (0 = background is not counted).
  std::vector<std::array<std::uint32_t, 8>> votes(65536);
  for (std::size_t p = 0; p < masks.mask.size(); ++p) {
    if (masks.mask[p] != 0 && masks.cls[p] != 0 && masks.cls[p] < 8) {
      ++votes[masks.mask[p]][masks.cls[p]];
    }
  }
  std::vector<std::uint8_t> out(65536, 0);
  for (std::size_t m = 1; m < votes.size(); ++m) {
    std::uint32_t best = 0;
    for (std::size_t c = 1; c < 8; ++c) {
      if (votes[m][c] > best) {
        best = votes[m][c];
        out[m] = static_cast<std::uint8_t>(c);
      }
    }
  }
  return out;
}

namespace {

// The pixel (u, v) of each point, or -1 where it is behind the camera or outside the image.
template <typename F>
void for_each_pixel(std::span<const geometry::Point> points, const io::Calib& calib, int width,
                    int height, F&& f) {
  const Eigen::Matrix4d to_rect = kitti::velo_to_rect_matrix(calib);
  const Eigen::Matrix<double, 3, 4> to_pixel = calib.p2 * to_rect;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector4d p(points[i].x, points[i].y, points[i].z, 1.0);
    if (to_rect.row(2).dot(p) < kMinDepth) {
      continue;
    }
    const Eigen::Vector3d h = to_pixel * p;
    const double u = std::floor(h.x() / h.z() + 0.5);
    const double v = std::floor(h.y() / h.z() + 0.5);
    if (u >= 0.0 && v >= 0.0 && u < width && v < height) {
      f(i, static_cast<int>(u), static_cast<int>(v));
    }
  }
}

}  // namespace

std::vector<std::uint8_t> in_image(std::span<const geometry::Point> points, const io::Calib& calib,
                                   int width, int height) {
  std::vector<std::uint8_t> out(points.size(), 0);
  for_each_pixel(points, calib, width, height,
                 [&](std::size_t i, int /*u*/, int /*v*/) { out[i] = 1; });
  return out;
}

PointMasks lift_masks(std::span<const geometry::Point> points, const io::Calib& calib,
                      const MaskImage& masks) {
  const std::vector<std::uint8_t> classes = mask_classes(masks);
  PointMasks out;
  out.mask.assign(points.size(), 0);
  out.cls.assign(points.size(), 0);
  out.in_image.assign(points.size(), 0);
  for_each_pixel(points, calib, masks.width, masks.height, [&](std::size_t i, int u, int v) {
    const std::size_t px = masks.index(u, v);
    out.in_image[i] = 1;
    const std::uint16_t m = masks.mask[px];
    if (m != 0) {
      // A mask whose pixels are all background is no thing: its points stay unlabelled.
      out.cls[i] = classes[m];
      out.mask[i] = classes[m] != 0 ? m : 0;
    } else {
      out.cls[i] = masks.cls[px];
    }
  });
  return out;
}

Segments segments_of(const PointMasks& lifted) {
  Segments s;
  s.instance.assign(lifted.mask.size(), -1);
  s.cls.assign(lifted.mask.size(), 0);
  for (std::size_t i = 0; i < lifted.mask.size(); ++i) {
    if (lifted.mask[i] != 0 && lifted.cls[i] != 0) {
      s.instance[i] = lifted.mask[i];
      s.cls[i] = lifted.cls[i];
    }
  }
  return s;
}

}  // namespace mixsup::autolabel
