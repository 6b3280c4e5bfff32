#include "mixsup/kitti/difficulty.hpp"

#include <array>

namespace mixsup::kitti {
namespace {

struct Limits {
  double min_height;  // exclusive, as in the devkit
  int max_occlusion;
  float max_truncation;  // float like Object::truncation, so a label's "0.15" meets 0.15
};

constexpr std::array<Limits, 3> kLimits{{{40.0F, 0, 0.15F}, {25.0F, 1, 0.30F}, {25.0F, 2, 0.50F}}};

}  // namespace

io::Difficulty kitti_difficulty(const io::Object& object) noexcept {
  if (object.type == io::ObjectType::dont_care) {
    return io::Difficulty::unknown;
  }
  const double height = static_cast<double>(object.bbox2d[3]) - object.bbox2d[1];
  for (std::size_t level = 0; level < kLimits.size(); ++level) {
    const Limits& lim = kLimits[level];
    if (height > lim.min_height && object.occlusion <= lim.max_occlusion &&
        object.truncation <= lim.max_truncation) {
      return static_cast<io::Difficulty>(level);
    }
  }
  return io::Difficulty::unknown;
}

}  // namespace mixsup::kitti
