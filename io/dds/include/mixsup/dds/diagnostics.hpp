#pragma once
// diagnostic_msgs/msg/DiagnosticArray, the ROS 2 way of reporting a node's health (what
// rqt_robot_monitor and Autoware's diagnostic aggregator read from /diagnostics): plain C++
// statuses in, the wire sample out, and back. These allocate: the node publishes from its host
// thread once per status period, never from the reader, worker or writer.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/dds/types.hpp"

namespace mixsup::dds {

// "OK", "WARN", "ERROR", "STALE", or "level N".
[[nodiscard]] std::string level_name(std::uint8_t level);

struct KeyValue {
  std::string key;
  std::string value;
};

struct Diagnostic {
  std::uint8_t level = diagnostic_level::kOk;
  std::string name;
  std::string message;
  std::string hardware_id;
  std::vector<KeyValue> values;
};

// Replaces what msg held with `statuses`, stamped and framed.
void fill_diagnostic_array(std::span<const Diagnostic> statuses, std::int64_t stamp_ns,
                           const char* frame_id, DiagnosticArrayMsg& msg);

// The statuses a received sample holds (null strings read as empty).
[[nodiscard]] std::vector<Diagnostic> read_diagnostic_array(const DiagnosticArrayMsg& msg);

// The value of `key` in d, or empty.
[[nodiscard]] std::string_view value_of(const Diagnostic& d, std::string_view key);

}  // namespace mixsup::dds
