#include "text.hpp"

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <system_error>

#include "mixsup/kitti/format_error.hpp"

namespace mixsup::kitti::detail {
namespace {

template <typename T>
std::optional<T> parse_number(std::string_view token) {
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
  }
  if (token.empty()) {
    return std::nullopt;
  }
  T value{};
  const char* const end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc{} || ptr != end) {
    return std::nullopt;
  }
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) {
      return std::nullopt;
    }
  }
  return value;
}

template <typename... Args>
void append_chars(std::string& out, Args... args) {
  std::array<char, 64> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), args...);
  // 64 characters hold any float or double in any format.
  out.append(buf.data(), ec == std::errc{} ? ptr : buf.data());
}

}  // namespace

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) {
    throw FileError(file, std::string("cannot open for reading: ") + std::strerror(errno));
  }
  const std::streamoff size = in.tellg();
  if (size < 0) {
    throw FileError(file, "cannot tell the file size");
  }
  std::string text(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    throw FileError(
        file, "read " + std::to_string(in.gcount()) + " of " + std::to_string(size) + " bytes");
  }
  return text;
}

void write_text(const std::filesystem::path& file, std::string_view text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw FileError(file, std::string("cannot open for writing: ") + std::strerror(errno));
  }
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) {
    throw FileError(file, "write failed");
  }
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
    }
    lines.push_back(line);
    if (nl == std::string_view::npos) {
      break;
    }
    text.remove_prefix(nl + 1);
  }
  return lines;
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) {
      ++i;
    }
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') {
      ++i;
    }
    if (i > start) {
      fields.push_back(line.substr(start, i - start));
    }
  }
  return fields;
}

std::optional<float> parse_float(std::string_view token) {
  return parse_number<float>(token);
}
std::optional<double> parse_double(std::string_view token) {
  return parse_number<double>(token);
}
std::optional<int> parse_int(std::string_view token) {
  return parse_number<int>(token);
}

void append_shortest(std::string& out, float value) {
  append_chars(out, value);
}
void append_shortest(std::string& out, double value) {
  append_chars(out, value);
}
void append_shortest_scientific(std::string& out, double value) {
  append_chars(out, value, std::chars_format::scientific);
}
void append_precision(std::string& out, double value, int digits) {
  append_chars(out, value, std::chars_format::general, digits);
}

}  // namespace mixsup::kitti::detail
