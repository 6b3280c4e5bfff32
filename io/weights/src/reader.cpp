#include "mixsup/weights/reader.hpp"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <new>
#include <nlohmann/json.hpp>
#include <numeric>
#include <span>
#include <string>
#include <string_view>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

#include "mixsup/weights/error.hpp"
#include "mixsup/weights/format.hpp"

#include "bytes.hpp"

namespace mixsup::weights {
namespace {

static_assert(std::endian::native == std::endian::little,
              "tensor pointers point into the little-endian file");

using detail::get_u32;
using detail::get_u64;

std::string hex32(std::uint32_t v) {
  char text[11];
  std::snprintf(text, sizeof text, "0x%08x", static_cast<unsigned>(v));
  return text;
}

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    s += (i == 0 ? "" : ", ") + std::to_string(shape[i]);
  }
  return s + "]";
}

std::byte* allocate_aligned(std::size_t bytes) noexcept {
  return static_cast<std::byte*>(::operator new (
      std::max<std::size_t>(bytes, 1), std::align_val_t{kPayloadAlignment}, std::nothrow));
}

void free_aligned(std::byte* p) noexcept {
  ::operator delete (p, std::align_val_t{kPayloadAlignment});
}

// What a validated file holds, before it is moved into the caller's WeightsFile.
struct Parsed {
  std::uint32_t version = 0;
  std::string architecture;
  std::string config;
  std::vector<TensorInfo> tensors;
};

// Every check the format allows, in the order that gives the most useful message: identity
// (magic, version) first, then sizes (truncation), then the checksum, then the contents.
Error validate(std::span<const std::byte> file, const std::string& source, Parsed& out) {
  const std::size_t size = file.size();
  const auto fail = [&source](ErrorCode code, const std::string& what) {
    return Error(code, source + ": " + what);
  };
  const std::size_t magic_seen = std::min(size, kMagic.size());
  if (std::memcmp(file.data(), kMagic.data(), magic_seen) != 0) {
    return fail(ErrorCode::not_weights_file, "not a mixsup weights file (bad magic)");
  }
  if (size < preamble::version + 4) {
    return fail(ErrorCode::truncated, "truncated: " + std::to_string(size) +
                                          " bytes, shorter than the " +
                                          std::to_string(kPreambleBytes) + "-byte preamble");
  }
  const std::uint32_t version = get_u32(file.data() + preamble::version);
  if (version != kFormatVersion) {
    return fail(ErrorCode::wrong_version, "wrong format version " + std::to_string(version) +
                                              " (this reader reads version " +
                                              std::to_string(kFormatVersion) + ")");
  }
  if (size < kPreambleBytes) {
    return fail(ErrorCode::truncated, "truncated: " + std::to_string(size) +
                                          " bytes, shorter than the " +
                                          std::to_string(kPreambleBytes) + "-byte preamble");
  }
  const std::byte* p = file.data();
  const std::uint32_t tensor_count = get_u32(p + preamble::tensor_count);
  const std::uint64_t header_bytes = get_u64(p + preamble::header_bytes);
  const std::uint64_t payload_bytes = get_u64(p + preamble::payload_bytes);
  const std::uint64_t arch_bytes = get_u32(p + preamble::arch_bytes);
  const std::uint64_t config_bytes = get_u64(p + preamble::config_bytes);
  const std::uint64_t table_bytes = get_u64(p + preamble::table_bytes);
  if (header_bytes < kPreambleBytes || header_bytes % kPayloadAlignment != 0 ||
      payload_bytes % kPayloadAlignment != 0) {
    return fail(ErrorCode::bad_header, "bad header: header size " + std::to_string(header_bytes) +
                                           " or payload size " + std::to_string(payload_bytes) +
                                           " is not a multiple of 64");
  }
  if (size < header_bytes) {
    return fail(ErrorCode::truncated, "truncated: " + std::to_string(size) +
                                          " bytes, shorter than its " +
                                          std::to_string(header_bytes) + "-byte header");
  }
  // header_bytes <= size here, so neither sum can wrap unless payload_bytes is absurd.
  if (payload_bytes > (std::uint64_t{1} << 62U) ||
      size < header_bytes + payload_bytes + kTrailerBytes) {
    return fail(ErrorCode::truncated,
                "truncated: " + std::to_string(size) + " bytes, header and payload need " +
                    std::to_string(header_bytes + payload_bytes) + " plus a " +
                    std::to_string(kTrailerBytes) + "-byte checksum");
  }
  const std::size_t checked = header_bytes + payload_bytes;
  if (size > checked + kTrailerBytes) {
    return fail(ErrorCode::bad_header,
                "bad header: " + std::to_string(size - checked - kTrailerBytes) +
                    " unexpected bytes after the checksum");
  }
  const std::uint32_t stored = get_u32(p + checked);
  const std::uint32_t computed = crc32(file.first(checked));
  if (stored != computed) {
    return fail(ErrorCode::corrupt, "corrupt: checksum mismatch (stored " + hex32(stored) +
                                        ", computed " + hex32(computed) + ")");
  }

  if (get_u32(p + preamble::reserved0) != 0 || get_u64(p + preamble::reserved1) != 0) {
    return fail(ErrorCode::bad_header, "bad header: reserved preamble fields are not zero");
  }
  const std::uint64_t arch_at = kPreambleBytes;
  const std::uint64_t config_at = arch_at + round_up(arch_bytes, 8);
  if (config_bytes > header_bytes || table_bytes > header_bytes) {
    return fail(ErrorCode::bad_header, "bad header: config or table larger than the header");
  }
  const std::uint64_t table_at = config_at + round_up(config_bytes, 8);
  if (table_at + table_bytes > header_bytes) {
    return fail(ErrorCode::bad_header, "bad header: architecture, config and table (" +
                                           std::to_string(table_at + table_bytes) +
                                           " bytes) overrun the " + std::to_string(header_bytes) +
                                           "-byte header");
  }
  Parsed parsed;
  parsed.version = version;
  parsed.architecture.assign(reinterpret_cast<const char*>(p + arch_at), arch_bytes);
  if (parsed.architecture.empty()) {
    return fail(ErrorCode::bad_header, "bad header: empty architecture name");
  }
  parsed.config.assign(reinterpret_cast<const char*>(p + config_at), config_bytes);
  if (!nlohmann::json::accept(parsed.config)) {
    return fail(ErrorCode::bad_config, "bad config: the config block is not valid JSON");
  }

  const std::byte* payload = p + header_bytes;
  std::uint64_t at = table_at;
  const std::uint64_t table_end = table_at + table_bytes;
  parsed.tensors.reserve(std::min<std::uint64_t>(tensor_count, table_bytes / 32));
  for (std::uint32_t i = 0; i < tensor_count; ++i) {
    const std::string entry = "bad table: entry " + std::to_string(i);
    if (table_end - at < kTableEntryFixedBytes) {
      return fail(ErrorCode::bad_table, entry + " runs past the table's end");
    }
    const std::uint64_t name_bytes = get_u32(p + at);
    const std::uint32_t dtype = get_u32(p + at + 4);
    const std::uint32_t rank = get_u32(p + at + 8);
    TensorInfo t;
    t.offset = get_u64(p + at + 16);
    t.bytes = get_u64(p + at + 24);
    if (get_u32(p + at + 12) != 0) {
      return fail(ErrorCode::bad_table, entry + ": reserved field is not zero");
    }
    if (rank > kMaxRank) {
      return fail(ErrorCode::bad_table,
                  entry + ": rank " + std::to_string(rank) + " > " + std::to_string(kMaxRank));
    }
    at += kTableEntryFixedBytes;
    if (table_end - at < 8ULL * rank + round_up(name_bytes, 8)) {
      return fail(ErrorCode::bad_table, entry + " runs past the table's end");
    }
    std::uint64_t count = 1;
    bool overflow = false;
    for (std::uint32_t k = 0; k < rank; ++k) {
      const std::uint64_t d = get_u64(p + at);
      at += 8;
      overflow =
          overflow || d > (std::uint64_t{1} << 62U) || __builtin_mul_overflow(count, d, &count);
      t.shape.push_back(static_cast<std::int64_t>(d));
    }
    t.name.assign(reinterpret_cast<const char*>(p + at), name_bytes);
    at += round_up(name_bytes, 8);
    const std::string named = "bad table: tensor '" + t.name + "'";
    if (t.name.empty() || t.name.find('\0') != std::string::npos) {
      return fail(ErrorCode::bad_table, entry + ": empty name or a NUL byte in it");
    }
    if (dtype != static_cast<std::uint32_t>(DType::float32)) {
      return fail(ErrorCode::bad_table, named + ": unknown dtype " + std::to_string(dtype));
    }
    t.dtype = DType::float32;
    if (overflow || count > (std::uint64_t{1} << 60U) || count * sizeof(float) != t.bytes) {
      return fail(ErrorCode::bad_table, named + ": byte size " + std::to_string(t.bytes) +
                                            " does not match shape " + shape_text(t.shape));
    }
    if (t.offset % kPayloadAlignment != 0) {
      return fail(ErrorCode::bad_table, named + ": misaligned offset " + std::to_string(t.offset) +
                                            " (not a multiple of 64)");
    }
    if (t.offset > payload_bytes || t.bytes > payload_bytes - t.offset) {
      return fail(ErrorCode::bad_table, named + ": bytes [" + std::to_string(t.offset) + ", +" +
                                            std::to_string(t.bytes) + ") out of range of the " +
                                            std::to_string(payload_bytes) + "-byte payload");
    }
    t.data = reinterpret_cast<const float*>(payload + t.offset);
    parsed.tensors.push_back(std::move(t));
  }
  if (at != table_end) {
    return fail(ErrorCode::bad_table, "bad table: " + std::to_string(table_end - at) +
                                          " bytes left after the last entry");
  }

  std::vector<std::size_t> order(parsed.tensors.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  const auto& ts = parsed.tensors;
  std::sort(order.begin(), order.end(),
            [&ts](std::size_t a, std::size_t b) { return ts[a].name < ts[b].name; });
  for (std::size_t k = 1; k < order.size(); ++k) {
    if (ts[order[k - 1]].name == ts[order[k]].name) {
      return fail(ErrorCode::bad_table,
                  "bad table: duplicate tensor name '" + ts[order[k]].name + "'");
    }
  }
  std::sort(order.begin(), order.end(), [&ts](std::size_t a, std::size_t b) {
    return ts[a].offset != ts[b].offset ? ts[a].offset < ts[b].offset : ts[a].bytes < ts[b].bytes;
  });
  for (std::size_t k = 1; k < order.size(); ++k) {
    const TensorInfo& a = ts[order[k - 1]];
    const TensorInfo& b = ts[order[k]];
    if (a.bytes > 0 && b.bytes > 0 && a.offset + a.bytes > b.offset) {
      return fail(ErrorCode::bad_table,
                  "bad table: tensors '" + a.name + "' and '" + b.name + "' overlap");
    }
  }
  // A NaN or infinity in a weight reaches every detection of every frame: refused here, with
  // the tensor's name, rather than found as garbage boxes at run time.
  for (const TensorInfo& t : ts) {
    const std::size_t n = t.bytes / sizeof(float);
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(t.data[i])) {
        return fail(ErrorCode::non_finite, "non-finite weights: tensor '" + t.name + "' holds " +
                                               std::to_string(t.data[i]) + " at element " +
                                               std::to_string(i) + " of " + std::to_string(n));
      }
    }
  }
  out = std::move(parsed);
  return {};
}

Error check_expectation(const Parsed& parsed, const Expectation& expected,
                        const std::string& source) {
  if (!expected.architecture.empty() && parsed.architecture != expected.architecture) {
    return {ErrorCode::architecture_mismatch, source + ": architecture mismatch: file holds '" +
                                                  parsed.architecture + "', expected '" +
                                                  expected.architecture + "'"};
  }
  for (const TensorSpec& spec : expected.tensors) {
    const auto it = std::find_if(parsed.tensors.begin(), parsed.tensors.end(),
                                 [&spec](const TensorInfo& t) { return t.name == spec.name; });
    if (it == parsed.tensors.end()) {
      return {ErrorCode::missing_tensor, source + ": missing tensor '" + spec.name + "' (" +
                                             parsed.architecture + " needs it)"};
    }
    if (it->shape != spec.shape) {
      return {ErrorCode::wrong_shape, source + ": wrong shape of tensor '" + spec.name +
                                          "': file " + shape_text(it->shape) + ", expected " +
                                          shape_text(spec.shape)};
    }
  }
  return {};
}

// Reads the whole file into a 64-byte aligned buffer; the caller frees it with free_aligned.
Error read_aligned(int fd, std::size_t size, const std::string& source, std::byte*& buffer) {
  buffer = allocate_aligned(size);
  if (buffer == nullptr) {
    return {ErrorCode::io, source + ": cannot allocate " + std::to_string(size) + " bytes"};
  }
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(fd, buffer + done, size - done, static_cast<off_t>(done));
    if (n < 0 && errno == EINTR) {
      continue;
    }
    if (n <= 0) {
      free_aligned(buffer);
      buffer = nullptr;
      return {ErrorCode::io, source + ": read failed after " + std::to_string(done) + " bytes"};
    }
    done += static_cast<std::size_t>(n);
  }
  return {};
}

Error load_impl(const std::filesystem::path& path, const Expectation& expected, LoadOptions options,
                std::byte*& bytes, std::size_t& size, bool& mapped, Parsed& parsed) {
  const std::string source = path.string();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    return {ErrorCode::io, source + ": cannot open (" + std::strerror(errno) + ")"};
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return {ErrorCode::io, source + ": not a regular file"};
  }
  size = static_cast<std::size_t>(st.st_size);
  mapped = false;
  bytes = nullptr;
  if (options.use_mmap && size > 0) {
    void* m = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m != MAP_FAILED) {
      bytes = static_cast<std::byte*>(m);
      mapped = true;
    }
  }
  if (!mapped) {
    Error error = read_aligned(fd, size, source, bytes);
    if (!error.ok()) {
      ::close(fd);
      return error;
    }
  }
  ::close(fd);
  Error error = validate(std::span<const std::byte>(bytes, size), source, parsed);
  if (error.ok()) {
    error = check_expectation(parsed, expected, source);
  }
  return error;
}

}  // namespace

std::string_view describe(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::ok:
      return "ok";
    case ErrorCode::io:
      return "input/output error";
    case ErrorCode::not_weights_file:
      return "not a weights file";
    case ErrorCode::wrong_version:
      return "wrong format version";
    case ErrorCode::truncated:
      return "truncated";
    case ErrorCode::corrupt:
      return "corrupt (checksum mismatch)";
    case ErrorCode::bad_header:
      return "bad header";
    case ErrorCode::bad_table:
      return "bad tensor table";
    case ErrorCode::bad_config:
      return "bad config";
    case ErrorCode::architecture_mismatch:
      return "architecture mismatch";
    case ErrorCode::missing_tensor:
      return "missing tensor";
    case ErrorCode::wrong_shape:
      return "wrong tensor shape";
    case ErrorCode::invalid_argument:
      return "invalid argument";
    case ErrorCode::non_finite:
      return "non-finite weights";
  }
  return "unknown error";
}

WeightsFile::WeightsFile(WeightsFile&& other) noexcept
    : bytes_(std::exchange(other.bytes_, nullptr)),
      size_(std::exchange(other.size_, 0)),
      mapped_(std::exchange(other.mapped_, false)),
      version_(std::exchange(other.version_, 0)),
      architecture_(std::move(other.architecture_)),
      config_(std::move(other.config_)),
      tensors_(std::move(other.tensors_)) {}

WeightsFile& WeightsFile::operator=(WeightsFile&& other) noexcept {
  if (this != &other) {
    release();
    bytes_ = std::exchange(other.bytes_, nullptr);
    size_ = std::exchange(other.size_, 0);
    mapped_ = std::exchange(other.mapped_, false);
    version_ = std::exchange(other.version_, 0);
    architecture_ = std::move(other.architecture_);
    config_ = std::move(other.config_);
    tensors_ = std::move(other.tensors_);
  }
  return *this;
}

WeightsFile::~WeightsFile() {
  release();
}

void WeightsFile::release() noexcept {
  if (bytes_ != nullptr) {
    if (mapped_) {
      ::munmap(bytes_, size_);
    } else {
      free_aligned(bytes_);
    }
  }
  bytes_ = nullptr;
  size_ = 0;
  mapped_ = false;
  tensors_.clear();
}

const TensorInfo* WeightsFile::find(std::string_view name) const noexcept {
  for (const TensorInfo& t : tensors_) {
    if (t.name == name) {
      return &t;
    }
  }
  return nullptr;
}

Error load_weights(const std::filesystem::path& path, const Expectation& expected, WeightsFile& out,
                   LoadOptions options) noexcept {
  std::byte* bytes = nullptr;
  std::size_t size = 0;
  bool mapped = false;
  try {
    Parsed parsed;
    Error error = load_impl(path, expected, options, bytes, size, mapped, parsed);
    if (!error.ok()) {
      WeightsFile discard;  // frees the mapping or buffer
      discard.bytes_ = bytes;
      discard.size_ = size;
      discard.mapped_ = mapped;
      return error;
    }
    WeightsFile loaded;
    loaded.bytes_ = bytes;
    loaded.size_ = size;
    loaded.mapped_ = mapped;
    loaded.version_ = parsed.version;
    loaded.architecture_ = std::move(parsed.architecture);
    loaded.config_ = std::move(parsed.config);
    loaded.tensors_ = std::move(parsed.tensors);
    out = std::move(loaded);
    return {};
  } catch (...) {
    // Only allocation can throw in here; the message fits the small-string buffer.
    WeightsFile discard;
    discard.bytes_ = bytes;
    discard.size_ = size;
    discard.mapped_ = mapped;
    return {ErrorCode::io, "out of memory"};
  }
}

Error parse_weights(std::span<const std::byte> bytes, const Expectation& expected, WeightsFile& out,
                    std::string_view source) noexcept {
  WeightsFile loaded;
  try {
    loaded.bytes_ = allocate_aligned(bytes.size());
    if (loaded.bytes_ == nullptr) {
      return {ErrorCode::io, "out of memory"};
    }
    loaded.size_ = bytes.size();
    if (!bytes.empty()) {
      std::memcpy(loaded.bytes_, bytes.data(), bytes.size());
    }
    const std::string name(source);
    Parsed parsed;
    Error error = validate(std::span<const std::byte>(loaded.bytes_, loaded.size_), name, parsed);
    if (error.ok()) {
      error = check_expectation(parsed, expected, name);
    }
    if (!error.ok()) {
      return error;
    }
    loaded.version_ = parsed.version;
    loaded.architecture_ = std::move(parsed.architecture);
    loaded.config_ = std::move(parsed.config);
    loaded.tensors_ = std::move(parsed.tensors);
    out = std::move(loaded);
    return {};
  } catch (...) {
    return {ErrorCode::io, "out of memory"};
  }
}

}  // namespace mixsup::weights
