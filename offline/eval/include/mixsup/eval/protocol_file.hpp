#pragma once
// The file by which a data set says which evaluation protocol fits it. `mixsup sim` writes
// "synthetic" there; a data set without the file (real KITTI) is evaluated as KITTI.

#include <filesystem>
#include <optional>
#include <string>

namespace mixsup::eval {

inline constexpr const char* kProtocolFileName = "eval_protocol.txt";

// Writes DIR/eval_protocol.txt holding `protocol` ("kitti" or "synthetic"). Throws
// kitti::FileError when it cannot be written, std::invalid_argument for another word.
void write_protocol_file(const std::filesystem::path& dir, const std::string& protocol);

// The protocol named in DIR/eval_protocol.txt; nullopt when there is no such file. Throws
// std::runtime_error naming the file when it holds anything but "kitti" or "synthetic".
[[nodiscard]] std::optional<std::string> read_protocol_file(const std::filesystem::path& dir);

}  // namespace mixsup::eval
