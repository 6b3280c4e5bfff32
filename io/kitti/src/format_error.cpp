#include "mixsup/kitti/format_error.hpp"

namespace mixsup::kitti {
namespace {

std::string message(const std::filesystem::path& file, std::size_t line, const std::string& what) {
  std::string m = file.string();
  if (line > 0) {
    m += ':';
    m += std::to_string(line);
  }
  m += ": ";
  m += what;
  return m;
}

}  // namespace

FileError::FileError(const std::filesystem::path& file, std::size_t line, const std::string& what)
    : std::runtime_error(message(file, line, what)), file_(file), line_(line) {}

}  // namespace mixsup::kitti
