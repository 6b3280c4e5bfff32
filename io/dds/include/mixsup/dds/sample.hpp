#pragma once
// Owning one C sample and pre-sizing its sequences, so that writing from it and taking into it
// reuse the same buffers frame after frame. Cyclone 0.10's deserialiser keeps a sequence's
// buffer when the incoming length fits its _maximum and reallocates it (only) when the length
// is larger and _release is true; strings are kept when the old string is at least as long as
// the new one (README.md, "Buffer reuse").

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#include <dds/dds.h>

#include "mixsup/dds/types.hpp"

namespace mixsup::dds {

// One zero-initialised Msg on Cyclone's heap, freed with everything it owns. Move-only; the
// address of the message never changes, so a moved Sample's pointers stay valid.
template <class Msg>
class Sample {
 public:
  Sample() : msg_(static_cast<Msg*>(dds_alloc(sizeof(Msg)))) { std::memset(msg_, 0, sizeof(Msg)); }
  ~Sample() { release(); }
  Sample(Sample&& other) noexcept : msg_(std::exchange(other.msg_, nullptr)) {}
  Sample& operator=(Sample&& other) noexcept {
    if (this != &other) {
      release();
      msg_ = std::exchange(other.msg_, nullptr);
    }
    return *this;
  }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;

  [[nodiscard]] Msg& get() noexcept { return *msg_; }
  [[nodiscard]] const Msg& get() const noexcept { return *msg_; }
  [[nodiscard]] Msg* operator->() noexcept { return msg_; }
  [[nodiscard]] const Msg* operator->() const noexcept { return msg_; }
  [[nodiscard]] Msg* ptr() noexcept { return msg_; }
  [[nodiscard]] const Msg* ptr() const noexcept { return msg_; }
  [[nodiscard]] static const dds_topic_descriptor_t* descriptor() noexcept {
    return TypeSupport<Msg>::descriptor();
  }

 private:
  void release() noexcept {
    if (msg_ != nullptr) {
      dds_sample_free(msg_, descriptor(), DDS_FREE_ALL);
      msg_ = nullptr;
    }
  }
  Msg* msg_;
};

// Grows seq's buffer to hold n elements (new elements zeroed; existing ones, and what they own,
// kept), sets _release so Cyclone owns and may regrow it, and leaves _length as it was (capped
// at the new maximum). Start-up code: it allocates.
template <class Seq>
void reserve(Seq& seq, std::uint32_t n) {
  using Elem = std::remove_pointer_t<decltype(seq._buffer)>;
  if (seq._buffer == nullptr || seq._maximum < n) {
    const std::size_t old_bytes = seq._buffer == nullptr ? 0 : sizeof(Elem) * seq._maximum;
    void* grown = dds_realloc(seq._buffer, sizeof(Elem) * n);
    std::memset(static_cast<char*>(grown) + old_bytes, 0, sizeof(Elem) * n - old_bytes);
    seq._buffer = static_cast<Elem*>(grown);
    seq._maximum = n;
  }
  seq._release = true;
  if (seq._length > seq._maximum) {
    seq._length = seq._maximum;
  }
}

// A string buffer of `capacity` bytes holding capacity - 1 non-NUL placeholder bytes: Cyclone
// reuses a string whose strlen is at least the incoming length, so a placeholder that long
// makes the first take reuse it too. Frees what *str held.
void reserve_string(char*& str, std::size_t capacity);

// Copies src into a buffer made by reserve_string (capacity bytes), truncating; false when
// src did not fit. No allocation.
bool copy_string(char* dst, std::size_t capacity, const char* src) noexcept;

// Bytes every frame_id buffer gets from the reserve_* helpers (NUL included).
inline constexpr std::size_t kFrameIdCapacity = 64;

}  // namespace mixsup::dds
