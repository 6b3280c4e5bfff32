#include "mixsup/io/frame.hpp"

#include <array>
#include <utility>

namespace mixsup::io {
namespace {

constexpr std::array<std::pair<ObjectType, std::string_view>, 9> kTypeNames{{
    {ObjectType::car, "Car"},
    {ObjectType::pedestrian, "Pedestrian"},
    {ObjectType::cyclist, "Cyclist"},
    {ObjectType::van, "Van"},
    {ObjectType::truck, "Truck"},
    {ObjectType::person_sitting, "Person_sitting"},
    {ObjectType::tram, "Tram"},
    {ObjectType::misc, "Misc"},
    {ObjectType::dont_care, "DontCare"},
}};

}  // namespace

std::string_view kitti_name(ObjectType type) noexcept {
  for (const auto& [t, n] : kTypeNames) {
    if (t == type) {
      return n;
    }
  }
  return "Unknown";
}

std::optional<ObjectType> parse_object_type(std::string_view kitti_name) noexcept {
  for (const auto& [t, n] : kTypeNames) {
    if (n == kitti_name) {
      return t;
    }
  }
  return std::nullopt;
}

std::optional<ObjectClass> label_class(ObjectType type) noexcept {
  switch (type) {
    case ObjectType::car:
      return ObjectClass::car;
    case ObjectType::pedestrian:
      return ObjectClass::pedestrian;
    case ObjectType::cyclist:
      return ObjectClass::cyclist;
    default:
      return std::nullopt;
  }
}

ObjectType object_type(ObjectClass cls) noexcept {
  switch (cls) {
    case ObjectClass::car:
      return ObjectType::car;
    case ObjectClass::pedestrian:
      return ObjectType::pedestrian;
    case ObjectClass::cyclist:
      return ObjectType::cyclist;
  }
  return ObjectType::misc;
}

std::string_view name(ObjectClass cls) noexcept {
  return kitti_name(object_type(cls));
}

std::string_view name(Difficulty difficulty) noexcept {
  switch (difficulty) {
    case Difficulty::easy:
      return "Easy";
    case Difficulty::moderate:
      return "Moderate";
    case Difficulty::hard:
      return "Hard";
    case Difficulty::unknown:
      return "Unknown";
  }
  return "Unknown";
}

std::string_view name(PointClass cls) noexcept {
  constexpr std::array<std::string_view, kNumPointClasses> kNames{
      "unknown",    "ground", "road",    "sidewalk", "building",   "fence",
      "vegetation", "pole",   "clutter", "car",      "pedestrian", "cyclist"};
  const auto i = static_cast<std::size_t>(cls);
  return i < kNames.size() ? kNames[i] : "unknown";
}

}  // namespace mixsup::io
