#pragma once
// The writers behind write_masks, one per layout.

#include <filesystem>

#include "mixsup/autolabel/masks.hpp"

namespace mixsup::autolabel::detail {

void write_mask_pngs(const std::filesystem::path& instance_png,
                     const std::filesystem::path& class_png, const MaskImage& masks);
void write_mask_json(const std::filesystem::path& file, const MaskImage& masks);
[[nodiscard]] std::vector<std::uint8_t> read_bytes(const std::filesystem::path& file);
void write_bytes(const std::filesystem::path& file, const std::vector<std::uint8_t>& bytes);

}  // namespace mixsup::autolabel::detail
