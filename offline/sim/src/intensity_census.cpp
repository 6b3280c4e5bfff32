#include "mixsup/sim/intensity_census.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "mixsup/geometry/points_in_box.hpp"

namespace mixsup::sim {
namespace {

constexpr float kCell = 2.0F;
constexpr float kGroundBand = 0.15F;
constexpr float kGroundMaxZ = -1.2F;  // a cell whose lowest point is higher holds no ground

std::int64_t cell_key(float x, float y) {
  const auto ix = static_cast<std::int64_t>(std::floor(x / kCell));
  const auto iy = static_cast<std::int64_t>(std::floor(y / kCell));
  return ix * 100'003 + iy;
}

bool in_view(const geometry::Point& p) {
  return p.x > 0.0F && std::abs(p.y) < 0.8F * p.x;
}

}  // namespace

std::string_view intensity_group_name(IntensityGroup g) noexcept {
  switch (g) {
    case IntensityGroup::road_near:
      return "ground 3-20 m";
    case IntensityGroup::road_far:
      return "ground 20-40 m";
    case IntensityGroup::car:
      return "car";
    case IntensityGroup::pedestrian:
      return "pedestrian";
    case IntensityGroup::cyclist:
      return "cyclist";
    case IntensityGroup::other:
      return "other above ground";
  }
  return "?";
}

void IntensityCensus::add(const io::Frame& frame) {
  ++frames_;
  const std::size_t n = frame.points.size();
  std::unordered_map<std::int64_t, float> lowest;
  for (const geometry::Point& p : frame.points) {
    auto [it, fresh] = lowest.try_emplace(cell_key(p.x, p.y), p.z);
    if (!fresh) {
      it->second = std::min(it->second, p.z);
    }
  }
  // -1: no box; otherwise the group of the box, or kIntensityGroups for another labelled type.
  std::vector<std::int32_t> group_of(n, -1);
  std::vector<std::uint8_t> mask(n);
  for (const io::Object& o : frame.objects) {
    if (o.type == io::ObjectType::dont_care) {
      continue;
    }
    std::int32_t g = static_cast<std::int32_t>(kIntensityGroups);
    if (o.type == io::ObjectType::car) {
      g = static_cast<std::int32_t>(IntensityGroup::car);
    } else if (o.type == io::ObjectType::pedestrian) {
      g = static_cast<std::int32_t>(IntensityGroup::pedestrian);
    } else if (o.type == io::ObjectType::cyclist) {
      g = static_cast<std::int32_t>(IntensityGroup::cyclist);
    }
    if (geometry::points_in_box(frame.points, o.box, geometry::Region::box3d, 0.0F, mask) !=
        geometry::Status::ok) {
      continue;
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (mask[i] != 0 && group_of[i] < 0) {
        group_of[i] = g;
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const geometry::Point& p = frame.points[i];
    if (!in_view(p) || group_of[i] == static_cast<std::int32_t>(kIntensityGroups)) {
      continue;
    }
    if (group_of[i] >= 0) {
      values_[static_cast<std::size_t>(group_of[i])].push_back(p.intensity);
      continue;
    }
    const float floor_z = lowest.at(cell_key(p.x, p.y));
    const bool ground = floor_z < kGroundMaxZ && p.z < floor_z + kGroundBand;
    if (!ground) {
      values_[static_cast<std::size_t>(IntensityGroup::other)].push_back(p.intensity);
      continue;
    }
    const float r = std::hypot(p.x, p.y);
    if (r >= 3.0F && r < 20.0F) {
      values_[static_cast<std::size_t>(IntensityGroup::road_near)].push_back(p.intensity);
    } else if (r >= 20.0F && r < 40.0F) {
      values_[static_cast<std::size_t>(IntensityGroup::road_far)].push_back(p.intensity);
    }
  }
}

IntensitySummary IntensityCensus::summary(IntensityGroup g) const {
  std::vector<float> v = values_[static_cast<std::size_t>(g)];
  IntensitySummary s;
  s.count = v.size();
  if (v.empty()) {
    return s;
  }
  std::sort(v.begin(), v.end());
  std::size_t zeros = 0;
  double sum = 0.0;
  bool hundredths = true;
  for (const float x : v) {
    zeros += x == 0.0F ? 1 : 0;
    sum += x;
    hundredths = hundredths && std::abs(x * 100.0F - std::round(x * 100.0F)) < 1e-3F;
  }
  constexpr std::array<double, 5> kAt{0.10, 0.25, 0.50, 0.75, 0.90};
  for (std::size_t k = 0; k < kAt.size(); ++k) {
    const auto idx = static_cast<std::size_t>(kAt[k] * static_cast<double>(v.size() - 1));
    s.quantile[k] = v[idx];
  }
  s.zero_share = static_cast<double>(zeros) / static_cast<double>(v.size());
  s.mean = sum / static_cast<double>(v.size());
  s.hundredths = hundredths;
  return s;
}

}  // namespace mixsup::sim
