#pragma once
// One frame's image masks, as a segmenter run elsewhere hands them over: per pixel of camera 2's
// image a mask id (0: no mask) and a class (0: background). Two file layouts (README.md):
//   <dir>/<frame>_instance.png  16-bit grey, the mask id per pixel
//   <dir>/<frame>_class.png     8-bit grey, the class code per pixel (mask_class_code)
// or
//   <dir>/<frame>.json          {"width", "height", "masks": [{"id", "class", "counts"}]}
// with row-major run lengths (background first), one class name per mask.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "mixsup/io/frame.hpp"

namespace mixsup::autolabel {

class MaskError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The class code of a thing type in the class PNG: 1 + the io::ObjectType value (Car 1,
// Pedestrian 2, Cyclist 3, Van 4, Truck 5, Person_sitting 6, Tram 7). Misc and DontCare are no
// things and have no code; 0 is background.
[[nodiscard]] std::optional<io::ObjectType> class_of_code(std::uint8_t code) noexcept;
[[nodiscard]] std::uint8_t mask_class_code(io::ObjectType type) noexcept;  // 0 for no thing
// Vehicle kinds link to each other in SAR (Car, Van, Truck, Tram).
[[nodiscard]] bool is_vehicle(io::ObjectType type) noexcept;

struct MaskImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> mask;  // row-major, 0: no mask
  std::vector<std::uint8_t> cls;    // row-major class codes, 0: background

  MaskImage() = default;
  MaskImage(int w, int h);
  [[nodiscard]] std::size_t index(int u, int v) const noexcept {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(u);
  }
};

enum class MaskFormat : std::uint8_t { png, json };
[[nodiscard]] std::optional<MaskFormat> parse_mask_format(std::string_view name) noexcept;
[[nodiscard]] std::string_view name(MaskFormat format) noexcept;

// Reads frame's masks from dir in whichever layout is there (PNG pair first). Throws MaskError
// naming the file for a missing, truncated or undecodable file, a size other than
// width x height, an unknown class code or name, or a mask id with two classes.
[[nodiscard]] MaskImage read_masks(const std::filesystem::path& dir, std::string_view frame,
                                   int width, int height);
[[nodiscard]] MaskImage read_mask_pngs(const std::filesystem::path& instance_png,
                                       const std::filesystem::path& class_png);
[[nodiscard]] MaskImage read_mask_json(const std::filesystem::path& file);

// Writes the layout's file(s) for frame into dir; throws MaskError on failure or on a mask with
// no single class (JSON) or an unknown class code.
void write_masks(const std::filesystem::path& dir, std::string_view frame, const MaskImage& masks,
                 MaskFormat format);

// Width and height of a PNG file (e.g. a KITTI image_2 frame), nullopt if it is none.
[[nodiscard]] std::optional<std::pair<int, int>> png_size(const std::filesystem::path& file);

// PNG bytes of a 16-bit (instance) or 8-bit (class) grey image, and the check both readers
// apply: a PNG signature and an IEND chunk at the very end (stb_image decodes some truncated
// files without complaint).
[[nodiscard]] std::vector<std::uint8_t> encode_png16(int width, int height,
                                                     const std::vector<std::uint16_t>& pixels);
[[nodiscard]] std::vector<std::uint8_t> encode_png8(int width, int height,
                                                    const std::vector<std::uint8_t>& pixels);

}  // namespace mixsup::autolabel
