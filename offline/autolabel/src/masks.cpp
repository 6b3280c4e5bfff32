#include "mixsup/autolabel/masks.hpp"

#include <array>

#include "mask_files.hpp"

namespace mixsup::autolabel {
namespace {

constexpr std::array<io::ObjectType, 7> kThings{
    io::ObjectType::car,  io::ObjectType::pedestrian, io::ObjectType::cyclist,
    io::ObjectType::van,  io::ObjectType::truck,      io::ObjectType::person_sitting,
    io::ObjectType::tram,
};

}  // namespace

std::optional<io::ObjectType> class_of_code(std::uint8_t code) noexcept {
  if (code == 0 || code > kThings.size()) {
    return std::nullopt;
  }
  return kThings[code - 1U];
}

std::uint8_t mask_class_code(io::ObjectType type) noexcept {
  for (std::size_t i = 0; i < kThings.size(); ++i) {
    if (kThings[i] == type) {
      return static_cast<std::uint8_t>(i + 1);
    }
  }
  return 0;
}

bool is_vehicle(io::ObjectType type) noexcept {
  return type == io::ObjectType::car || type == io::ObjectType::van ||
         type == io::ObjectType::truck || type == io::ObjectType::tram;
}

MaskImage::MaskImage(int w, int h)
    : width(w),
      height(h),
      mask(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0),
      cls(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0) {
  if (w <= 0 || h <= 0) {
    throw MaskError("a mask image needs a positive size, got " + std::to_string(w) + " x " +
                    std::to_string(h));
  }
}

std::optional<MaskFormat> parse_mask_format(std::string_view name) noexcept {
  if (name == "png") {
    return MaskFormat::png;
  }
  if (name == "json") {
    return MaskFormat::json;
  }
  return std::nullopt;
}

std::string_view name(MaskFormat format) noexcept {
  return format == MaskFormat::png ? "png" : "json";
}

MaskImage read_masks(const std::filesystem::path& dir, std::string_view frame, int width,
                     int height) {
  const std::string stem(frame);
  const auto instance = dir / (stem + "_instance.png");
  const auto cls = dir / (stem + "_class.png");
  const auto json = dir / (stem + ".json");
  MaskImage m;
  std::filesystem::path shown;
  if (std::filesystem::exists(instance) || std::filesystem::exists(cls)) {
    m = read_mask_pngs(instance, cls);
    shown = instance;
  } else if (std::filesystem::exists(json)) {
    m = read_mask_json(json);
    shown = json;
  } else {
    throw MaskError("no masks for frame '" + stem + "' in " + dir.string() + " (want " +
                    instance.filename().string() + " and " + cls.filename().string() + ", or " +
                    json.filename().string() + ")");
  }
  if (m.width != width || m.height != height) {
    throw MaskError(shown.string() + ": masks are " + std::to_string(m.width) + " x " +
                    std::to_string(m.height) + " pixels, the frame's image is " +
                    std::to_string(width) + " x " + std::to_string(height));
  }
  return m;
}

}  // namespace mixsup::autolabel

namespace mixsup::autolabel {

void write_masks(const std::filesystem::path& dir, std::string_view frame, const MaskImage& masks,
                 MaskFormat format) {
  const std::string stem(frame);
  for (const std::uint8_t c : masks.cls) {
    if (c != 0 && !class_of_code(c)) {
      throw MaskError("frame '" + stem + "': class code " + std::to_string(c) + " is unknown");
    }
  }
  if (format == MaskFormat::png) {
    detail::write_mask_pngs(dir / (stem + "_instance.png"), dir / (stem + "_class.png"), masks);
  } else {
    detail::write_mask_json(dir / (stem + ".json"), masks);
  }
}

}  // namespace mixsup::autolabel
