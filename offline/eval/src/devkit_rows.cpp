// Reading label and result rows the way evaluate_object.cpp's fscanf loops do.

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "mixsup/eval/devkit.hpp"

namespace mixsup::eval::devkit {
namespace {

// The conversions of fscanf's %s, %lf and %d on a text: each skips whitespace (newlines
// included), then takes the longest prefix it can convert. A failed conversion consumes
// nothing, so the next record starts at the field that failed, as with fscanf.
class Scanner {
 public:
  explicit Scanner(std::string_view text) : text_(text) {}

  bool more() {
    skip_space();
    return pos_ < text_.size();
  }

  bool word(std::string& out) {
    skip_space();
    const std::size_t begin = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) {
      ++pos_;
    }
    out.assign(text_.substr(begin, pos_ - begin));
    return pos_ > begin;
  }

  bool real(double& out) {
    const std::string token = next_token();
    if (token.empty()) {
      return false;
    }
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str()) {
      return false;
    }
    pos_ += static_cast<std::size_t>(end - token.c_str());
    out = v;
    return true;
  }

  bool integer(std::int32_t& out) {
    const std::string token = next_token();
    if (token.empty()) {
      return false;
    }
    char* end = nullptr;
    const long v = std::strtol(token.c_str(), &end, 10);
    if (end == token.c_str()) {
      return false;
    }
    pos_ += static_cast<std::size_t>(end - token.c_str());
    out = static_cast<std::int32_t>(v);
    return true;
  }

 private:
  static bool is_space(char c) noexcept { return std::isspace(static_cast<unsigned char>(c)) != 0; }
  void skip_space() noexcept {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      ++pos_;
    }
  }
  // The characters up to the next whitespace, NUL-terminated for strtod / strtol.
  std::string next_token() {
    skip_space();
    std::size_t end = pos_;
    while (end < text_.size() && !is_space(text_[end])) {
      ++end;
    }
    return std::string(text_.substr(pos_, end - pos_));
  }

  std::string_view text_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<Row> parse_ground_truth(std::string_view text) {
  // "%s %lf %d %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf" == 15
  std::vector<Row> rows;
  Scanner s(text);
  while (s.more()) {
    Row g;
    const bool ok = s.word(g.type) && s.real(g.truncation) && s.integer(g.occlusion) &&
                    s.real(g.alpha) && s.real(g.x1) && s.real(g.y1) && s.real(g.x2) &&
                    s.real(g.y2) && s.real(g.h) && s.real(g.w) && s.real(g.l) && s.real(g.t1) &&
                    s.real(g.t2) && s.real(g.t3) && s.real(g.ry);
    if (ok) {
      rows.push_back(std::move(g));
    }
  }
  return rows;
}

std::vector<Row> parse_detections(std::string_view text) {
  // "%s %lf %lf %lf ... %lf" == 16: truncation and occlusion are read and thrown away.
  std::vector<Row> rows;
  Scanner s(text);
  while (s.more()) {
    Row d;
    double trash = 0.0;
    const bool ok = s.word(d.type) && s.real(trash) && s.real(trash) && s.real(d.alpha) &&
                    s.real(d.x1) && s.real(d.y1) && s.real(d.x2) && s.real(d.y2) && s.real(d.h) &&
                    s.real(d.w) && s.real(d.l) && s.real(d.t1) && s.real(d.t2) && s.real(d.t3) &&
                    s.real(d.ry) && s.real(d.score);
    if (ok) {
      rows.push_back(std::move(d));
    }
  }
  return rows;
}

std::string read_text(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw std::runtime_error(file.string() + ": is a directory, not a label or result file");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw std::runtime_error(file.string() + ": cannot be read");
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  return buf.str();
}

}  // namespace mixsup::eval::devkit
