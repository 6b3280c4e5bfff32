#pragma once
// A hand-made camera for the autolabel tests: camera 2 at the LiDAR's origin looking along +x,
// focal length 10 pixels, principal point (10, 5) of a 20 x 10 image, so a LiDAR point (x, y, z)
// lands on pixel (10 - 10 y / x, 5 - 10 z / x).

#include "mixsup/io/frame.hpp"

namespace mixsup::autolabel::test {

inline io::Calib hand_calib() {
  io::Calib c;
  c.p2 << 10, 0, 10, 0,  //
      0, 10, 5, 0,       //
      0, 0, 1, 0;
  c.r0_rect.setIdentity();
  c.tr_velo_to_cam << 0, -1, 0, 0,  // rect x = -velo y
      0, 0, -1, 0,                  // rect y = -velo z
      1, 0, 0, 0;                   // rect z = velo x
  return c;
}

inline constexpr int kWidth = 20;
inline constexpr int kHeight = 10;

}  // namespace mixsup::autolabel::test
