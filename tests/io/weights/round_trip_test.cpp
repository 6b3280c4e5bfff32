#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/tensor.hpp"
#include "mixsup/weights/format.hpp"
#include "mixsup/weights/reader.hpp"
#include "mixsup/weights/writer.hpp"

#include "sample.hpp"

namespace mixsup::weights {
namespace {

using testing::kArchitecture;
using testing::kConfig;
using testing::Sample;
using testing::ScratchDir;

Expectation full_expectation(const Sample& s) {
  Expectation e{kArchitecture, {}};
  for (std::size_t i = 0; i < s.names.size(); ++i) {
    e.tensors.push_back({s.names[i], s.shapes[i]});
  }
  return e;
}

void expect_same_as_sample(const WeightsFile& file, const Sample& s) {
  EXPECT_EQ(file.architecture(), kArchitecture);
  EXPECT_EQ(file.config_json(), kConfig);
  EXPECT_EQ(file.version(), kFormatVersion);
  ASSERT_EQ(file.tensors().size(), s.names.size());
  for (std::size_t i = 0; i < s.names.size(); ++i) {
    const TensorInfo& t = file.tensors()[i];
    EXPECT_EQ(t.name, s.names[i]);
    EXPECT_EQ(t.shape, s.shapes[i]);
    EXPECT_EQ(t.dtype, DType::float32);
    ASSERT_EQ(t.count(), s.data[i].size()) << t.name;
    EXPECT_TRUE(nn::is_aligned(t.data)) << t.name;
    EXPECT_EQ(t.offset % kPayloadAlignment, 0U) << t.name;
    if (!s.data[i].empty()) {
      EXPECT_EQ(std::memcmp(t.data, s.data[i].data(), s.data[i].size() * sizeof(float)), 0)
          << t.name << " differs bitwise";
    }
    EXPECT_EQ(file.find(s.names[i]), &t);
  }
  EXPECT_EQ(file.find("no.such.tensor"), nullptr);
}

TEST(WeightsRoundTrip, MappedAndReadFilesGiveBackEveryBitAlignedAndNamed) {
  const Sample s;
  const ScratchDir dir("round_trip");
  const std::filesystem::path path = dir.path() / "model.mxw";
  const std::vector<TensorSource> sources = s.sources();
  const Error written = write_weights(path, kArchitecture, kConfig, sources);
  ASSERT_TRUE(written.ok()) << written.message();
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "model.mxw.tmp"));

  for (const bool use_mmap : {true, false}) {
    SCOPED_TRACE(use_mmap ? "mmap" : "read");
    WeightsFile file;
    const Error error = load_weights(path, full_expectation(s), file, {use_mmap});
    ASSERT_TRUE(error.ok()) << error.message();
    EXPECT_EQ(file.memory_mapped(), use_mmap);
    expect_same_as_sample(file, s);
  }
}

TEST(WeightsRoundTrip, BytesInMemoryParseLikeAFile) {
  const Sample s;
  const std::vector<std::byte> bytes = s.bytes();
  // A copy at an odd address: the reader must still hand out aligned tensors.
  std::vector<std::byte> shifted(bytes.size() + 1);
  std::memcpy(shifted.data() + 1, bytes.data(), bytes.size());
  WeightsFile file;
  const Error error =
      parse_weights(std::span<const std::byte>(shifted).subspan(1), full_expectation(s), file);
  ASSERT_TRUE(error.ok()) << error.message();
  EXPECT_FALSE(file.memory_mapped());
  expect_same_as_sample(file, s);
}

TEST(WeightsRoundTrip, LayoutFollowsTheReadme) {
  const Sample s;
  const std::vector<std::byte> b = s.bytes();
  ASSERT_GE(b.size(), kPreambleBytes);
  EXPECT_EQ(std::memcmp(b.data(), "MIXSUPW\0", 8), 0);
  EXPECT_EQ(testing::get_u32(b, preamble::version), 1U);
  EXPECT_EQ(testing::get_u32(b, preamble::tensor_count), s.names.size());
  const std::uint64_t header = testing::get_u64(b, preamble::header_bytes);
  const std::uint64_t payload = testing::get_u64(b, preamble::payload_bytes);
  EXPECT_EQ(header % 64, 0U);
  EXPECT_EQ(payload % 64, 0U);
  EXPECT_EQ(b.size(), header + payload + kTrailerBytes);
  const std::string arch(reinterpret_cast<const char*>(b.data() + 64),
                         testing::get_u32(b, preamble::arch_bytes));
  EXPECT_EQ(arch, kArchitecture);
  // First tensor at payload offset 0, its floats right there.
  const std::size_t entry = testing::table_entry(b, 0);
  EXPECT_EQ(testing::get_u64(b, entry + 16), 0U);
  float first = 0.0F;
  std::memcpy(&first, b.data() + header, sizeof first);
  EXPECT_EQ(first, s.data[0][0]);
  EXPECT_EQ(testing::get_u32(b, b.size() - 4),
            crc32(std::span<const std::byte>(b.data(), b.size() - 4)));
}

TEST(WeightsRoundTrip, MovedFileKeepsItsTensors) {
  const Sample s;
  const std::vector<std::byte> bytes = s.bytes();
  WeightsFile a;
  ASSERT_TRUE(parse_weights(bytes, {}, a).ok());
  const float* p = a.find("backbone.0.weight")->data;
  WeightsFile b(std::move(a));
  EXPECT_EQ(b.find("backbone.0.weight")->data, p);
  WeightsFile c;
  c = std::move(b);
  expect_same_as_sample(c, s);
}

TEST(WeightsRoundTrip, FailedLoadLeavesThePreviousFile) {
  const Sample s;
  std::vector<std::byte> bytes = s.bytes();
  WeightsFile file;
  ASSERT_TRUE(parse_weights(bytes, {}, file).ok());
  bytes[bytes.size() / 2] ^= std::byte{0x01};
  EXPECT_EQ(parse_weights(bytes, {}, file).code(), ErrorCode::corrupt);
  expect_same_as_sample(file, s);
}

TEST(WeightsWriter, RefusesWhatItCannotStore) {
  const std::vector<float> four(4, 1.0F);
  std::vector<std::byte> out;
  const auto write = [&out](std::string_view arch, std::string_view config,
                            std::vector<TensorSource> t) {
    return serialize_weights(arch, config, t, out);
  };
  Error e = write("", "{}", {});
  EXPECT_EQ(e.code(), ErrorCode::invalid_argument);
  EXPECT_NE(e.message().find("empty architecture"), std::string::npos) << e.message();
  e = write("a", "{not json", {});
  EXPECT_NE(e.message().find("not valid JSON"), std::string::npos) << e.message();
  e = write("a", "{}", {{"w", {2, 2}, four}, {"w", {4}, four}});
  EXPECT_NE(e.message().find("duplicate tensor name 'w'"), std::string::npos) << e.message();
  e = write("a", "{}", {{"w", {3}, four}});
  EXPECT_NE(e.message().find("has 4 floats, its shape needs 3"), std::string::npos) << e.message();
  e = write("a", "{}", {{"w", {-4}, four}});
  EXPECT_NE(e.message().find("negative dimension"), std::string::npos) << e.message();
  e = write("a", "{}", {{"", {4}, four}});
  EXPECT_NE(e.message().find("name is empty"), std::string::npos) << e.message();
  EXPECT_TRUE(out.empty());
  EXPECT_TRUE(write("a", "{}", {{"w", {4}, four}}).ok());
  EXPECT_FALSE(out.empty());
}

}  // namespace
}  // namespace mixsup::weights
