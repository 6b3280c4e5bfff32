// Checkpoint file (little-endian):
//   0  magic "MIXSUPCK"          8 bytes
//   8  format version            u32
//   12 reserved, zero            u32
//   16 header bytes H            u64
//   24 payload bytes P           u64
//   32 header: UTF-8 JSON {params: [{name, shape}], step, adam_steps, replicas, extra}
//   32 + H payload: every parameter's floats (training_params order, running statistics
//      included), then per trainable parameter its Adam first and second moments (double)
//   32 + H + P  CRC-32 (IEEE) of everything before it
// Bit patterns are stored as they are, so a resumed run continues with the same numbers.

#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>
#include <vector>

#include "mixsup/train/graph_trainer.hpp"
#include "mixsup/weights/format.hpp"

namespace mixsup::train {

namespace {

static_assert(std::endian::native == std::endian::little,
              "checkpoints store host floats; a big-endian host needs byte swapping");

constexpr std::array<char, 8> kMagic = {'M', 'I', 'X', 'S', 'U', 'P', 'C', 'K'};
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kPreamble = 32;
constexpr std::size_t kTrailer = 4;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why) {
  throw CheckpointError("checkpoint '" + path.string() + "': " + why);
}

template <typename T>
void put(std::vector<std::byte>& out, const T& v) {
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

template <typename T>
void put_all(std::vector<std::byte>& out, std::span<const T> values) {
  const auto* p = reinterpret_cast<const std::byte*>(values.data());
  out.insert(out.end(), p, p + values.size_bytes());
}

template <typename T>
T get(const std::vector<std::byte>& in, std::size_t at) {
  T v{};
  std::memcpy(&v, in.data() + at, sizeof(T));
  return v;
}

}  // namespace

void GraphTrainer::save_checkpoint(const std::filesystem::path& path,
                                   std::string_view extra_json) const {
  nlohmann::json extra;
  try {
    extra = nlohmann::json::parse(extra_json);
  } catch (const nlohmann::json::exception& e) {
    fail(path, std::string("extra state is not JSON: ") + e.what());
  }
  nlohmann::json header;
  header["params"] = nlohmann::json::array();
  for (const GraphParam& p : params_) {
    header["params"].push_back({{"name", p.name}, {"shape", p.shape}});
  }
  header["step"] = steps_;
  header["adam_steps"] = adam_->steps();
  header["replicas"] = config_.replicas;
  header["extra"] = extra;
  const std::string text = header.dump();

  std::vector<std::byte> payload;
  for (const GraphParam& p : params_) {
    put_all<float>(payload, p.value);
  }
  for (std::size_t i = 0; i < trainable_.size(); ++i) {
    put_all<double>(payload, adam_->first_moment(i));
    put_all<double>(payload, adam_->second_moment(i));
  }

  std::vector<std::byte> file;
  file.reserve(kPreamble + text.size() + payload.size() + kTrailer);
  put_all<char>(file, kMagic);
  put<std::uint32_t>(file, kVersion);
  put<std::uint32_t>(file, 0);
  put<std::uint64_t>(file, text.size());
  put<std::uint64_t>(file, payload.size());
  put_all<char>(file, std::span<const char>(text.data(), text.size()));
  file.insert(file.end(), payload.begin(), payload.end());
  put<std::uint32_t>(file, weights::crc32(file));

  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) {
      fail(tmp, "cannot open for writing");
    }
    os.write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
    os.flush();
    if (!os) {
      fail(tmp, "write failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    fail(path, "cannot rename the temporary file into place: " + ec.message());
  }
}

std::string GraphTrainer::load_checkpoint(const std::filesystem::path& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) {
    fail(path, "cannot open");
  }
  std::vector<char> raw((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
  std::vector<std::byte> file(raw.size());
  std::memcpy(file.data(), raw.data(), raw.size());
  if (file.size() < kPreamble + kTrailer) {
    fail(path, "truncated: " + std::to_string(file.size()) + " bytes, shorter than the preamble");
  }
  if (std::memcmp(file.data(), kMagic.data(), kMagic.size()) != 0) {
    fail(path, "not a mixsup checkpoint (bad magic)");
  }
  const auto version = get<std::uint32_t>(file, 8);
  if (version != kVersion) {
    fail(path, "format version " + std::to_string(version) + ", this build reads " +
                   std::to_string(kVersion));
  }
  const auto header_bytes = get<std::uint64_t>(file, 16);
  const auto payload_bytes = get<std::uint64_t>(file, 24);
  if (get<std::uint32_t>(file, 12) != 0 || header_bytes > file.size() ||
      payload_bytes > file.size()) {
    fail(path, "bad preamble (reserved field or sizes)");
  }
  const std::uint64_t expected = kPreamble + header_bytes + payload_bytes + kTrailer;
  if (file.size() < expected) {
    fail(path, "truncated: " + std::to_string(file.size()) + " bytes, the preamble says " +
                   std::to_string(expected));
  }
  if (file.size() > expected) {
    fail(path, std::to_string(file.size() - expected) + " bytes after the checksum");
  }
  const std::span<const std::byte> body(file.data(), file.size() - kTrailer);
  if (weights::crc32(body) != get<std::uint32_t>(file, file.size() - kTrailer)) {
    fail(path, "corrupt: checksum mismatch");
  }
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(
        std::string_view(reinterpret_cast<const char*>(file.data() + kPreamble), header_bytes));
  } catch (const nlohmann::json::exception& e) {
    fail(path, std::string("header is not JSON: ") + e.what());
  }
  std::int64_t step = 0;
  std::int64_t adam_steps = 0;
  std::string extra;
  try {
    const nlohmann::json& ps = header.at("params");
    if (ps.size() != params_.size()) {
      fail(path, std::to_string(ps.size()) + " parameters, the graph has " +
                     std::to_string(params_.size()));
    }
    for (std::size_t i = 0; i < params_.size(); ++i) {
      const auto name = ps[i].at("name").get<std::string>();
      const auto shape = ps[i].at("shape").get<std::vector<std::int64_t>>();
      if (name != params_[i].name || shape != params_[i].shape) {
        fail(path, "parameter " + std::to_string(i) + " is '" + name + "' " +
                       nlohmann::json(shape).dump() + ", the graph has '" + params_[i].name + "' " +
                       nlohmann::json(params_[i].shape).dump());
      }
    }
    step = header.at("step").get<std::int64_t>();
    adam_steps = header.at("adam_steps").get<std::int64_t>();
    extra = header.at("extra").dump();
  } catch (const nlohmann::json::exception& e) {
    fail(path, std::string("bad header: ") + e.what());
  }
  std::size_t need = 0;
  for (const GraphParam& p : params_) {
    need += p.value.size() * sizeof(float);
  }
  for (const int i : trainable_) {
    need += 2 * params_[static_cast<std::size_t>(i)].value.size() * sizeof(double);
  }
  if (need != payload_bytes) {
    fail(path, "payload of " + std::to_string(payload_bytes) + " bytes, the graph needs " +
                   std::to_string(need));
  }
  std::size_t at = kPreamble + header_bytes;
  std::vector<std::vector<float>> values;
  for (const GraphParam& p : params_) {
    std::vector<float>& v = values.emplace_back(p.value.size());
    std::memcpy(v.data(), file.data() + at, v.size() * sizeof(float));
    at += v.size() * sizeof(float);
  }
  std::vector<std::vector<double>> m;
  std::vector<std::vector<double>> v;
  for (const int i : trainable_) {
    const std::size_t n = params_[static_cast<std::size_t>(i)].value.size();
    std::vector<double>& mi = m.emplace_back(n);
    std::memcpy(mi.data(), file.data() + at, n * sizeof(double));
    at += n * sizeof(double);
    std::vector<double>& vi = v.emplace_back(n);
    std::memcpy(vi.data(), file.data() + at, n * sizeof(double));
    at += n * sizeof(double);
  }
  try {
    adam_->restore(adam_steps, std::move(m), std::move(v));
  } catch (const TrainError& e) {
    fail(path, e.what());
  }
  for (std::size_t i = 0; i < params_.size(); ++i) {
    // Into the existing storage: Adam holds spans of it.
    std::copy(values[i].begin(), values[i].end(), params_[i].value.begin());
  }
  steps_ = step;
  return extra;
}

}  // namespace mixsup::train
