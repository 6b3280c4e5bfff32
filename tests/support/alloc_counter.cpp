#include "mixsup/testing/alloc_counter.hpp"

#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MIXSUP_INTERPOSE_HEAP 0
#else
#define MIXSUP_INTERPOSE_HEAP 1
#endif

namespace {
// initial-exec TLS of plain integers: reading it never allocates, so the hooks cannot recurse.
__attribute__((tls_model("initial-exec"))) thread_local bool t_counting = false;
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t t_allocations = 0;
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t t_frees = 0;

inline void count_allocation() noexcept {
  if (t_counting) {
    ++t_allocations;
  }
}
inline void count_free(const void* p) noexcept {
  if (t_counting && p != nullptr) {
    ++t_frees;
  }
}
}  // namespace

namespace mixsup::testing {

bool counting_available() noexcept {
  return MIXSUP_INTERPOSE_HEAP != 0;
}

CountHeapCalls::CountHeapCalls() noexcept {
  t_allocations = 0;
  t_frees = 0;
  t_counting = true;
}

CountHeapCalls::~CountHeapCalls() {
  t_counting = false;
}

HeapCounts CountHeapCalls::counts() const noexcept {
  return {t_allocations, t_frees};
}

}  // namespace mixsup::testing

#if MIXSUP_INTERPOSE_HEAP
// glibc's real allocator, exported under these names.
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count_allocation();
  return __libc_realloc(p, size);
}
void free(void* p) {
  count_free(p);
  __libc_free(p);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count_allocation();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) {
    return 22;  // EINVAL
  }
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) {
    return 12;  // ENOMEM
  }
  *out = p;
  return 0;
}
}  // extern "C"

namespace {
void* new_or_throw(std::size_t size) {
  count_allocation();
  void* p = __libc_malloc(size == 0 ? 1 : size);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}
void* new_aligned_or_throw(std::size_t size, std::align_val_t al) {
  count_allocation();
  void* p = __libc_memalign(static_cast<std::size_t>(al), size == 0 ? 1 : size);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}
void release(void* p) noexcept {
  count_free(p);
  __libc_free(p);
}
}  // namespace

void* operator new(std::size_t size) {
  return new_or_throw(size);
}
void* operator new[](std::size_t size) {
  return new_or_throw(size);
}
void* operator new(std::size_t size, std::align_val_t al) {
  return new_aligned_or_throw(size, al);
}
void* operator new[](std::size_t size, std::align_val_t al) {
  return new_aligned_or_throw(size, al);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  count_allocation();
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  count_allocation();
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
  count_allocation();
  return __libc_memalign(static_cast<std::size_t>(al), size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, std::align_val_t al, const std::nothrow_t&) noexcept {
  count_allocation();
  return __libc_memalign(static_cast<std::size_t>(al), size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept {
  release(p);
}
void operator delete[](void* p) noexcept {
  release(p);
}
void operator delete(void* p, std::size_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  release(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  release(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  release(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  release(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  release(p);
}
#endif
