#pragma once
// The label-set file: JSON, documented in offline/labels/README.md. It records the data set,
// the configuration (mode, share, boost, noise, click noise, seed) and every label with its
// object index and point ids, so an experiment can be re-run exactly.

#include <filesystem>
#include <string>
#include <string_view>

#include "mixsup/labels/label_set.hpp"

namespace mixsup::labels {

inline constexpr std::string_view kLabelSetFormat = "mixsup-label-set";
inline constexpr int kLabelSetVersion = 1;

[[nodiscard]] std::string label_set_to_json(const LabelSet& set);
// source names the text in error messages (usually the file path).
[[nodiscard]] LabelSet label_set_from_json(std::string_view text, std::string_view source);

// Throw LabelError naming the file, and for malformed content the offending key.
void write_label_set(const std::filesystem::path& path, const LabelSet& set);
[[nodiscard]] LabelSet read_label_set(const std::filesystem::path& path);

}  // namespace mixsup::labels
