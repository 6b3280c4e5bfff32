#pragma once
// Labels on pictures (legends, scale bars) with a built-in 5 x 7 pixel font, so a picture needs
// no font file. Upper-case letters, digits and a little punctuation; lower case is drawn upper
// case, any other character as a space.

#include <string_view>

#include "mixsup/render/bev.hpp"

namespace mixsup::render {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;

// Width in pixels of `text` at `scale` (each font pixel is scale x scale), one font pixel apart.
[[nodiscard]] int text_width(std::string_view text, int scale) noexcept;
// Draws `text` with its top-left corner at (x, y); pixels outside the image are skipped.
void draw_text(Image& image, int x, int y, std::string_view text, Rgb colour, int scale);

}  // namespace mixsup::render
