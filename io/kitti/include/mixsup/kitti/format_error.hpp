#pragma once
// Errors of the KITTI reader and writer. Offline code throws them; the message always names
// the file, and for text files the 1-based line, so a user can open the file at the fault.

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace mixsup::kitti {

// A file that cannot be opened, read, listed or written.
class FileError : public std::runtime_error {
 public:
  FileError(const std::filesystem::path& file, std::size_t line, const std::string& what);
  FileError(const std::filesystem::path& file, const std::string& what)
      : FileError(file, 0, what) {}

  [[nodiscard]] const std::filesystem::path& file() const noexcept { return file_; }
  [[nodiscard]] std::size_t line() const noexcept { return line_; }  // 0: not a text line

 private:
  std::filesystem::path file_;
  std::size_t line_;
};

// A file whose content breaks the format: "FILE:LINE: what" (or "FILE: what" for binary).
class FormatError : public FileError {
 public:
  using FileError::FileError;
};

}  // namespace mixsup::kitti
