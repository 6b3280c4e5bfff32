#pragma once
// Text helpers shared by the calib and label readers and writers (not installed).

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mixsup::kitti::detail {

// The whole file as bytes; throws FileError if it cannot be read.
[[nodiscard]] std::string read_text(const std::filesystem::path& file);
// Writes through a temporary-free ofstream; throws FileError on failure.
void write_text(const std::filesystem::path& file, std::string_view text);

// Lines without their '\n' (and a trailing '\r'), in file order; line i is number i + 1.
[[nodiscard]] std::vector<std::string_view> split_lines(std::string_view text);
// Fields separated by spaces or tabs.
[[nodiscard]] std::vector<std::string_view> split_fields(std::string_view line);

// Whole-token, finite numbers only ("1.5x", "nan", "" are rejected). A leading '+' is allowed.
[[nodiscard]] std::optional<float> parse_float(std::string_view token);
[[nodiscard]] std::optional<double> parse_double(std::string_view token);
[[nodiscard]] std::optional<int> parse_int(std::string_view token);

// The shortest decimal text that reads back to the same value.
void append_shortest(std::string& out, float value);
void append_shortest(std::string& out, double value);
void append_shortest_scientific(std::string& out, double value);
// value with `digits` significant digits (1..17).
void append_precision(std::string& out, double value, int digits);

}  // namespace mixsup::kitti::detail
