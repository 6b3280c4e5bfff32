// The only translation unit that compiles stb_image_write (Debian's libstb-dev header).
#include <stdexcept>

#include "mixsup/render/bev.hpp"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO_FOPEN_S
#include <stb/stb_image_write.h>

namespace mixsup::render {

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0) {
    throw std::runtime_error("write_png: empty image for " + path.string());
  }
  const int ok =
      stbi_write_png(path.c_str(), image.width, image.height, 3, image.rgb.data(), image.width * 3);
  if (ok == 0) {
    throw std::runtime_error("write_png: cannot write " + path.string());
  }
}

}  // namespace mixsup::render
