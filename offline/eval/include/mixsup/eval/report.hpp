#pragma once
// The evaluation as people read it (a Markdown table) and as programs read it (JSON with every
// number: config, counts, thresholds, counts per threshold, recall, the 41 precision samples
// and both APs of each class, level and metric, and the means).

#include <filesystem>
#include <string>

#include "mixsup/eval/evaluate.hpp"

namespace mixsup::eval {

// A header line (frames, predictions, thresholds, rules), then one row per class and metric and
// the mean rows: AP R40 and R11 per level (percent, 2 decimals) and the valid ground truth per
// level. "-" where a class has no ground truth at a level.
[[nodiscard]] std::string format_table(const EvalResult& result);

// Pretty-printed JSON; undefined APs are null.
[[nodiscard]] std::string to_json(const EvalResult& result);
// Throws kitti::FileError when the file cannot be written.
void write_json(const std::filesystem::path& file, const EvalResult& result);

// Writes `text` to `file` whole; throws kitti::FileError when it cannot.
void write_text(const std::filesystem::path& file, const std::string& text);

}  // namespace mixsup::eval
