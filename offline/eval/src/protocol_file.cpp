#include "mixsup/eval/protocol_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "mixsup/kitti/format_error.hpp"

namespace mixsup::eval {
namespace {
bool known(const std::string& p) {
  return p == "kitti" || p == "synthetic";
}
}  // namespace

void write_protocol_file(const std::filesystem::path& dir, const std::string& protocol) {
  if (!known(protocol)) {
    throw std::invalid_argument("write_protocol_file: '" + protocol +
                                "' is not kitti or synthetic");
  }
  const std::filesystem::path file = dir / kProtocolFileName;
  std::ofstream out(file, std::ios::binary);
  out << protocol << "\n";
  if (!out) {
    throw kitti::FileError(file, "cannot write");
  }
}

std::optional<std::string> read_protocol_file(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / kProtocolFileName;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    return std::nullopt;
  }
  std::ifstream in(file, std::ios::binary);
  std::string word;
  in >> word;
  if (!known(word)) {
    throw std::runtime_error(file.string() + ": names protocol '" + word +
                             "'; expected kitti or synthetic");
  }
  return word;
}

}  // namespace mixsup::eval
