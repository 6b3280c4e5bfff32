#include "mixsup/weights/writer.hpp"

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "mixsup/weights/error.hpp"
#include "mixsup/weights/format.hpp"

#include "bytes.hpp"

namespace mixsup::weights {
namespace {

// Float payloads are copied as host bytes, and the reader hands out pointers into the file.
static_assert(std::endian::native == std::endian::little, "the weights file is little-endian");

Error invalid(const std::string& what) {
  return {ErrorCode::invalid_argument, "weights: " + what};
}

}  // namespace

Error serialize_weights(std::string_view architecture, std::string_view config_json,
                        std::span<const TensorSource> tensors, std::vector<std::byte>& out) {
  using detail::put_u32;
  using detail::put_u64;
  if (architecture.empty()) {
    return invalid("empty architecture name");
  }
  if (!nlohmann::json::accept(config_json)) {
    return invalid("config for '" + std::string(architecture) + "' is not valid JSON");
  }
  std::set<std::string_view> names;
  std::uint64_t table_bytes = 0;
  std::uint64_t payload_bytes = 0;
  std::vector<std::uint64_t> offsets;
  offsets.reserve(tensors.size());
  for (const TensorSource& t : tensors) {
    if (t.name.empty() || t.name.find('\0') != std::string::npos) {
      return invalid("a tensor name is empty or holds a NUL byte");
    }
    if (!names.insert(t.name).second) {
      return invalid("duplicate tensor name '" + t.name + "'");
    }
    if (t.shape.size() > kMaxRank) {
      return invalid("tensor '" + t.name + "' has rank " + std::to_string(t.shape.size()) + " > " +
                     std::to_string(kMaxRank));
    }
    std::uint64_t count = 1;
    for (const std::int64_t d : t.shape) {
      if (d < 0) {
        return invalid("tensor '" + t.name + "' has a negative dimension");
      }
      if (__builtin_mul_overflow(count, static_cast<std::uint64_t>(d), &count)) {
        return invalid("tensor '" + t.name + "' has more elements than 2^64");
      }
    }
    if (count != t.data.size()) {
      return invalid("tensor '" + t.name + "' has " + std::to_string(t.data.size()) +
                     " floats, its shape needs " + std::to_string(count));
    }
    table_bytes += kTableEntryFixedBytes + 8 * t.shape.size() + round_up(t.name.size(), 8);
    payload_bytes = round_up(payload_bytes, kPayloadAlignment);
    offsets.push_back(payload_bytes);
    payload_bytes += count * sizeof(float);
  }
  payload_bytes = round_up(payload_bytes, kPayloadAlignment);

  const std::uint64_t arch_at = kPreambleBytes;
  const std::uint64_t config_at = arch_at + round_up(architecture.size(), 8);
  const std::uint64_t table_at = config_at + round_up(config_json.size(), 8);
  const std::uint64_t header_bytes = round_up(table_at + table_bytes, kPayloadAlignment);
  const std::uint64_t payload_at = header_bytes;

  std::vector<std::byte> file(header_bytes + payload_bytes + kTrailerBytes, std::byte{0});
  std::memcpy(file.data() + preamble::magic, kMagic.data(), kMagic.size());
  put_u32(file, preamble::version, kFormatVersion);
  put_u32(file, preamble::tensor_count, static_cast<std::uint32_t>(tensors.size()));
  put_u64(file, preamble::header_bytes, header_bytes);
  put_u64(file, preamble::payload_bytes, payload_bytes);
  put_u32(file, preamble::arch_bytes, static_cast<std::uint32_t>(architecture.size()));
  put_u64(file, preamble::config_bytes, config_json.size());
  put_u64(file, preamble::table_bytes, table_bytes);
  std::memcpy(file.data() + arch_at, architecture.data(), architecture.size());
  if (!config_json.empty()) {
    std::memcpy(file.data() + config_at, config_json.data(), config_json.size());
  }
  std::size_t at = table_at;
  for (std::size_t i = 0; i < tensors.size(); ++i) {
    const TensorSource& t = tensors[i];
    put_u32(file, at, static_cast<std::uint32_t>(t.name.size()));
    put_u32(file, at + 4, static_cast<std::uint32_t>(DType::float32));
    put_u32(file, at + 8, static_cast<std::uint32_t>(t.shape.size()));
    put_u64(file, at + 16, offsets[i]);
    put_u64(file, at + 24, t.data.size() * sizeof(float));
    at += kTableEntryFixedBytes;
    for (const std::int64_t d : t.shape) {
      put_u64(file, at, static_cast<std::uint64_t>(d));
      at += 8;
    }
    std::memcpy(file.data() + at, t.name.data(), t.name.size());
    at += round_up(t.name.size(), 8);
    if (!t.data.empty()) {
      std::memcpy(file.data() + payload_at + offsets[i], t.data.data(), t.data.size_bytes());
    }
  }
  const std::size_t checked = header_bytes + payload_bytes;
  put_u32(file, checked, crc32(std::span<const std::byte>(file.data(), checked)));
  out = std::move(file);
  return {};
}

Error write_weights(const std::filesystem::path& path, std::string_view architecture,
                    std::string_view config_json, std::span<const TensorSource> tensors) {
  std::vector<std::byte> bytes;
  Error error = serialize_weights(architecture, config_json, tensors, bytes);
  if (!error.ok()) {
    return error;
  }
  std::filesystem::path temporary = path;
  temporary += ".tmp";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    file.close();
    if (!file) {
      return {ErrorCode::io, temporary.string() + ": cannot write"};
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    return {ErrorCode::io, path.string() + ": cannot rename the written file into place"};
  }
  return {};
}

}  // namespace mixsup::weights
