#pragma once
// Replaces a file so that a crash at any moment leaves either the old or the new content,
// never a mix or nothing: write a temporary beside it, fsync it, rename it over the file, fsync
// the folder (POSIX rename is atomic within a file system).

#include <filesystem>
#include <string_view>

namespace mixsup::annotate {

// Throws std::runtime_error naming the file when any step fails; the old file is then intact.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace mixsup::annotate
