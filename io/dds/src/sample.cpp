#include "mixsup/dds/sample.hpp"

namespace mixsup::dds {

void reserve_string(char*& str, std::size_t capacity) {
  dds_free(str);
  str = nullptr;
  if (capacity == 0) {
    return;
  }
  str = static_cast<char*>(dds_alloc(capacity));
  std::memset(str, 'x', capacity - 1);
  str[capacity - 1] = '\0';
}

bool copy_string(char* dst, std::size_t capacity, const char* src) noexcept {
  if (dst == nullptr || capacity == 0) {
    return false;
  }
  const char* from = src == nullptr ? "" : src;
  const std::size_t length = std::strlen(from);
  const std::size_t n = length < capacity ? length : capacity - 1;
  std::memcpy(dst, from, n);
  dst[n] = '\0';
  return n == length;
}

}  // namespace mixsup::dds
