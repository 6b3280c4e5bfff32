#pragma once
// The weights loader runs at runtime start-up, so it reports errors as values: a code a caller
// can branch on and a message for a person that names the file and the fault.

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>

namespace mixsup::weights {

enum class ErrorCode : std::uint8_t {
  ok,
  io,                     // cannot open, stat, map, read or write the file
  not_weights_file,       // bad magic
  wrong_version,          // another format version
  truncated,              // shorter than its preamble, header or payload says
  corrupt,                // checksum mismatch
  bad_header,             // inconsistent preamble sizes or reserved fields
  bad_table,              // a tensor entry out of range, misaligned, overlapping, duplicate ...
  bad_config,             // the config block is not UTF-8 JSON
  architecture_mismatch,  // another architecture than the caller expects
  missing_tensor,         // the caller expects a tensor the file lacks
  wrong_shape,            // a tensor's shape differs from the caller's expectation
  invalid_argument,       // writer or folding input that cannot be stored or folded
  non_finite,             // a tensor holds a NaN or an infinity
};

[[nodiscard]] std::string_view describe(ErrorCode code) noexcept;

class Error {
 public:
  Error() = default;
  Error(ErrorCode code, std::string message) : code_(code), message_(std::move(message)) {}

  [[nodiscard]] bool ok() const noexcept { return code_ == ErrorCode::ok; }
  [[nodiscard]] ErrorCode code() const noexcept { return code_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  ErrorCode code_ = ErrorCode::ok;
  std::string message_;
};

}  // namespace mixsup::weights
