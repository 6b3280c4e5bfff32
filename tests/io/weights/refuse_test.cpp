// Every kind of bad weights file is refused with its own code and a message naming the fault.
// Faults past the checksum are crafted with the checksum re-sealed, so they reach their check.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/weights/format.hpp"
#include "mixsup/weights/reader.hpp"

#include "sample.hpp"

namespace mixsup::weights {
namespace {

using testing::get_u32;
using testing::get_u64;
using testing::put_u32;
using testing::put_u64;
using testing::reseal;
using testing::Sample;
using testing::table_entry;

class WeightsRefuse : public ::testing::Test {
 protected:
  // Loads `bytes` from a file (mapped and read) and from memory: all three must agree.
  Error load(const std::vector<std::byte>& bytes, const Expectation& expected = {}) {
    const std::filesystem::path path = dir_.path() / "bad.mxw";
    testing::write_bytes(path, bytes);
    WeightsFile mapped;
    const Error a = load_weights(path, expected, mapped, {true});
    WeightsFile read;
    const Error b = load_weights(path, expected, read, {false});
    WeightsFile memory;
    const Error c = parse_weights(bytes, expected, memory, path.string());
    EXPECT_EQ(a.code(), b.code());
    EXPECT_EQ(a.message(), b.message());
    EXPECT_EQ(a.code(), c.code());
    EXPECT_EQ(a.message(), c.message());
    if (!a.ok()) {
      EXPECT_TRUE(mapped.tensors().empty());
      EXPECT_TRUE(read.tensors().empty());
      EXPECT_TRUE(memory.tensors().empty());
      EXPECT_NE(a.message().find(path.string()), std::string::npos) << a.message();
    }
    return a;
  }

  static void expect(const Error& e, ErrorCode code, const std::string& text) {
    EXPECT_EQ(e.code(), code) << e.message();
    EXPECT_NE(e.message().find(text), std::string::npos)
        << "message '" << e.message() << "' lacks '" << text << "'";
  }

  Sample sample_;
  std::vector<std::byte> good_ = sample_.bytes();
  testing::ScratchDir dir_{"refuse"};
};

TEST_F(WeightsRefuse, GoodFileLoads) {
  EXPECT_TRUE(load(good_).ok());
}

TEST_F(WeightsRefuse, TruncatedAtEveryPartOfTheFile) {
  const std::size_t header = get_u64(good_, preamble::header_bytes);
  const std::size_t lengths[] = {
      0, 5, 11, 40, 63, 64, header - 1, header, header + 100, good_.size() - 5, good_.size() - 1};
  for (const std::size_t n : lengths) {
    SCOPED_TRACE("length " + std::to_string(n));
    const std::vector<std::byte> cut(good_.begin(), good_.begin() + static_cast<std::ptrdiff_t>(n));
    const Error e = load(cut);
    expect(e, ErrorCode::truncated, "truncated: " + std::to_string(n) + " bytes");
    if (n < 64) {
      expect(e, ErrorCode::truncated, "shorter than the 64-byte preamble");
    } else if (n < header) {
      expect(e, ErrorCode::truncated, "-byte header");
    } else {
      expect(e, ErrorCode::truncated, "byte checksum");
    }
  }
}

TEST_F(WeightsRefuse, FlippedPayloadByteIsCorrupt) {
  for (const std::size_t at : {get_u64(good_, preamble::header_bytes) + 3, good_.size() - 9}) {
    std::vector<std::byte> b = good_;
    b[at] ^= std::byte{0x10};
    expect(load(b), ErrorCode::corrupt, "corrupt: checksum mismatch");
  }
  std::vector<std::byte> b = good_;
  b[b.size() - 1] ^= std::byte{0x80};  // the stored checksum itself
  expect(load(b), ErrorCode::corrupt, "checksum mismatch");
}

TEST_F(WeightsRefuse, WrongMagicIsNotAWeightsFile) {
  std::vector<std::byte> b = good_;
  b[3] = std::byte{'X'};
  expect(load(b), ErrorCode::not_weights_file, "not a mixsup weights file (bad magic)");
  const std::vector<std::byte> text = {std::byte{'{'}, std::byte{'}'}};
  expect(load(text), ErrorCode::not_weights_file, "bad magic");
}

TEST_F(WeightsRefuse, NextVersionIsRefusedBeforeAnythingElse) {
  std::vector<std::byte> b = good_;
  put_u32(b, preamble::version, kFormatVersion + 1);
  expect(load(b), ErrorCode::wrong_version, "wrong format version 2 (this reader reads version 1)");
  put_u32(b, preamble::version, 0);
  expect(load(b), ErrorCode::wrong_version, "wrong format version 0");
}

TEST_F(WeightsRefuse, MisalignedOffsetInACraftedTable) {
  std::vector<std::byte> b = good_;
  const std::size_t entry = table_entry(b, 1);  // pfn.linear.bias
  put_u64(b, entry + 16, get_u64(b, entry + 16) + 4);
  reseal(b);
  expect(load(b), ErrorCode::bad_table, "tensor 'pfn.linear.bias': misaligned offset");
}

TEST_F(WeightsRefuse, OffsetOutOfRange) {
  std::vector<std::byte> b = good_;
  const std::size_t entry = table_entry(b, 2);
  put_u64(b, entry + 16, get_u64(b, preamble::payload_bytes));
  reseal(b);
  expect(load(b), ErrorCode::bad_table, "tensor 'backbone.0.weight': bytes [");
  expect(load(b), ErrorCode::bad_table, "out of range");
}

TEST_F(WeightsRefuse, OverlappingTensors) {
  std::vector<std::byte> b = good_;
  // head.heatmap.bias (3 floats) moved onto the middle of backbone.0.weight.
  const std::size_t backbone = table_entry(b, 2);
  const std::size_t head = table_entry(b, 3);
  put_u64(b, head + 16, get_u64(b, backbone + 16) + 128);
  reseal(b);
  expect(load(b), ErrorCode::bad_table,
         "tensors 'backbone.0.weight' and 'head.heatmap.bias' overlap");
}

TEST_F(WeightsRefuse, DuplicateNames) {
  std::vector<std::byte> b = good_;
  const std::size_t scalar = table_entry(b, 4);
  const std::size_t empty = table_entry(b, 5);
  ASSERT_EQ(get_u32(b, scalar), 6U);
  ASSERT_EQ(get_u32(b, empty), 5U);
  // "empty" and "scalar" both pad to 8 name bytes, so renaming entry 5 keeps the table size.
  put_u32(b, empty, 6);
  const std::size_t name_at = empty + kTableEntryFixedBytes + 8 * get_u32(b, empty + 8);
  const char* name = "scalar";
  for (std::size_t i = 0; i < 6; ++i) {
    b[name_at + i] = static_cast<std::byte>(name[i]);
  }
  reseal(b);
  expect(load(b), ErrorCode::bad_table, "duplicate tensor name 'scalar'");
}

TEST_F(WeightsRefuse, UnknownDtype) {
  std::vector<std::byte> b = good_;
  put_u32(b, table_entry(b, 0) + 4, 7);
  reseal(b);
  expect(load(b), ErrorCode::bad_table, "tensor 'pfn.linear.weight': unknown dtype 7");
}

TEST_F(WeightsRefuse, ByteSizeNotMatchingShape) {
  std::vector<std::byte> b = good_;
  const std::size_t entry = table_entry(b, 0);
  put_u64(b, entry + 24, get_u64(b, entry + 24) - 4);
  reseal(b);
  expect(load(b), ErrorCode::bad_table, "does not match shape [9, 64]");
}

TEST_F(WeightsRefuse, ConfigThatIsNotJson) {
  std::vector<std::byte> b = good_;
  b[kPreambleBytes + round_up(get_u32(b, preamble::arch_bytes), 8)] = std::byte{'x'};
  reseal(b);
  expect(load(b), ErrorCode::bad_config, "config block is not valid JSON");
}

TEST_F(WeightsRefuse, BytesAfterTheChecksum) {
  std::vector<std::byte> b = good_;
  b.push_back(std::byte{0});
  expect(load(b), ErrorCode::bad_header, "1 unexpected bytes after the checksum");
}

TEST_F(WeightsRefuse, HeaderSizesThatDoNotAddUp) {
  std::vector<std::byte> b = good_;
  put_u64(b, preamble::table_bytes, get_u64(b, preamble::header_bytes));
  reseal(b);
  expect(load(b), ErrorCode::bad_header, "overrun the");
  b = good_;
  put_u64(b, preamble::header_bytes, get_u64(b, preamble::header_bytes) + 4);
  reseal(b);
  expect(load(b), ErrorCode::bad_header, "is not a multiple of 64");
}

TEST_F(WeightsRefuse, ReservedFieldsMustBeZero) {
  std::vector<std::byte> b = good_;
  put_u32(b, preamble::reserved0, 1);
  // A flipped bit is corruption first: the checksum is checked before the header's contents.
  expect(load(b), ErrorCode::corrupt, "checksum mismatch");
  reseal(b);
  expect(load(b), ErrorCode::bad_header, "reserved preamble fields are not zero");
  b = good_;
  put_u32(b, table_entry(b, 3) + 12, 5);
  reseal(b);
  expect(load(b), ErrorCode::bad_table, "entry 3: reserved field is not zero");
}

TEST_F(WeightsRefuse, ArchitectureMismatch) {
  expect(load(good_, {"centerpoint_v1", {}}), ErrorCode::architecture_mismatch,
         "architecture mismatch: file holds 'pointpillars_v1', expected 'centerpoint_v1'");
}

TEST_F(WeightsRefuse, MissingTensor) {
  const Expectation e{testing::kArchitecture,
                      {{"pfn.linear.weight", {9, 64}}, {"head.box.weight", {1, 1, 64, 7}}}};
  expect(load(good_, e), ErrorCode::missing_tensor, "missing tensor 'head.box.weight'");
}

TEST_F(WeightsRefuse, WrongShape) {
  const Expectation e{testing::kArchitecture, {{"backbone.0.weight", {3, 3, 64, 128}}}};
  expect(load(good_, e), ErrorCode::wrong_shape,
         "wrong shape of tensor 'backbone.0.weight': file [3, 3, 64, 64], expected "
         "[3, 3, 64, 128]");
}

TEST_F(WeightsRefuse, MissingFileIsAnIoError) {
  WeightsFile file;
  const Error e = load_weights(dir_.path() / "absent.mxw", {}, file);
  EXPECT_EQ(e.code(), ErrorCode::io);
  EXPECT_NE(e.message().find("cannot open"), std::string::npos) << e.message();
  const Error d = load_weights(dir_.path(), {}, file);
  EXPECT_EQ(d.code(), ErrorCode::io);
}

// One file per fault: the codes are pairwise different, so a caller can tell them apart.
TEST_F(WeightsRefuse, EachFaultHasItsOwnCode) {
  std::set<ErrorCode> codes;
  std::vector<std::byte> b(good_.begin(), good_.begin() + 100);
  codes.insert(load(b).code());
  b = good_;
  b[b.size() - 10] ^= std::byte{1};
  codes.insert(load(b).code());
  b = good_;
  b[0] = std::byte{0};
  codes.insert(load(b).code());
  b = good_;
  put_u32(b, preamble::version, 9);
  codes.insert(load(b).code());
  b = good_;
  put_u32(b, table_entry(b, 0) + 4, 2);
  reseal(b);
  codes.insert(load(b).code());
  codes.insert(load(good_, {"other", {}}).code());
  codes.insert(load(good_, {"", {{"x", {1}}}}).code());
  codes.insert(load(good_, {"", {{"scalar", {1}}}}).code());
  EXPECT_EQ(codes.size(), 8U);
  EXPECT_EQ(codes.count(ErrorCode::ok), 0U);
  for (const ErrorCode c : codes) {
    EXPECT_NE(describe(c), "unknown error");
  }
}

TEST_F(WeightsRefuse, NonFiniteWeightsAreRefusedWithTheTensorsName) {
  struct Case {
    std::size_t tensor;
    std::size_t element;
    float value;
    const char* text;
  };
  for (const Case c : {Case{1, 5, std::numeric_limits<float>::quiet_NaN(), "nan"},
                       Case{2, 36863, std::numeric_limits<float>::infinity(), "inf"},
                       Case{4, 0, -std::numeric_limits<float>::infinity(), "-inf"}}) {
    Sample bad = sample_;
    bad.data[c.tensor][c.element] = c.value;
    const Error e = load(bad.bytes());
    const std::string name = bad.names[c.tensor];
    SCOPED_TRACE(name);
    expect(e, ErrorCode::non_finite, "non-finite weights: tensor '" + name + "' holds " + c.text);
    expect(e, ErrorCode::non_finite, "at element " + std::to_string(c.element) + " of ");
    EXPECT_EQ(describe(e.code()), "non-finite weights");
  }
  // The largest finite values and denormals load.
  Sample edge = sample_;
  edge.data[0][0] = std::numeric_limits<float>::max();
  edge.data[0][1] = -std::numeric_limits<float>::max();
  edge.data[0][2] = std::numeric_limits<float>::denorm_min();
  EXPECT_TRUE(load(edge.bytes()).ok());
}

}  // namespace
}  // namespace mixsup::weights
