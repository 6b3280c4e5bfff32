#pragma once
// The page, embedded into the binary at build time (embed_assets.cmake), so that the program
// serves it from wherever it is installed or built and never reads a file for it.

#include <string_view>

namespace mixsup::annotate {

[[nodiscard]] std::string_view index_html() noexcept;
[[nodiscard]] std::string_view app_js() noexcept;

}  // namespace mixsup::annotate
