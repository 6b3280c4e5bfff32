#include "mixsup/dds/diagnostics.hpp"

#include <cstring>

#include <dds/dds.h>

#include "mixsup/dds/time.hpp"

namespace mixsup::dds {

namespace {

char* dup(const std::string& s) {
  return dds_string_dup(s.c_str());
}

std::string text(const char* s) {
  return s == nullptr ? std::string() : std::string(s);
}

template <class Seq>
void allocate(Seq& seq, std::size_t n) {
  using Elem = std::remove_pointer_t<decltype(seq._buffer)>;
  seq._buffer = n == 0 ? nullptr : static_cast<Elem*>(dds_alloc(sizeof(Elem) * n));
  if (n != 0) {
    std::memset(seq._buffer, 0, sizeof(Elem) * n);
  }
  seq._length = static_cast<std::uint32_t>(n);
  seq._maximum = static_cast<std::uint32_t>(n);
  seq._release = true;
}

}  // namespace

std::string level_name(std::uint8_t level) {
  switch (level) {
    case diagnostic_level::kOk:
      return "OK";
    case diagnostic_level::kWarn:
      return "WARN";
    case diagnostic_level::kError:
      return "ERROR";
    case diagnostic_level::kStale:
      return "STALE";
    default:
      return "level " + std::to_string(level);
  }
}

void fill_diagnostic_array(std::span<const Diagnostic> statuses, std::int64_t stamp_ns,
                           const char* frame_id, DiagnosticArrayMsg& msg) {
  dds_sample_free(&msg, TypeSupport<DiagnosticArrayMsg>::descriptor(), DDS_FREE_CONTENTS);
  std::memset(&msg, 0, sizeof msg);
  from_ns(stamp_ns, msg.header.stamp);
  msg.header.frame_id = dds_string_dup(frame_id != nullptr ? frame_id : "");
  allocate(msg.status, statuses.size());
  for (std::size_t i = 0; i < statuses.size(); ++i) {
    const Diagnostic& d = statuses[i];
    DiagnosticStatusMsg& s = msg.status._buffer[i];
    s.level = d.level;
    s.name = dup(d.name);
    s.message = dup(d.message);
    s.hardware_id = dup(d.hardware_id);
    allocate(s.values, d.values.size());
    for (std::size_t k = 0; k < d.values.size(); ++k) {
      s.values._buffer[k].key = dup(d.values[k].key);
      s.values._buffer[k].value = dup(d.values[k].value);
    }
  }
}

std::vector<Diagnostic> read_diagnostic_array(const DiagnosticArrayMsg& msg) {
  std::vector<Diagnostic> out;
  for (std::uint32_t i = 0; i < msg.status._length && msg.status._buffer != nullptr; ++i) {
    const DiagnosticStatusMsg& s = msg.status._buffer[i];
    Diagnostic d{.level = s.level,
                 .name = text(s.name),
                 .message = text(s.message),
                 .hardware_id = text(s.hardware_id),
                 .values = {}};
    for (std::uint32_t k = 0; k < s.values._length && s.values._buffer != nullptr; ++k) {
      d.values.push_back({text(s.values._buffer[k].key), text(s.values._buffer[k].value)});
    }
    out.push_back(std::move(d));
  }
  return out;
}

std::string_view value_of(const Diagnostic& d, std::string_view key) {
  for (const KeyValue& kv : d.values) {
    if (kv.key == key) {
      return kv.value;
    }
  }
  return {};
}

}  // namespace mixsup::dds
