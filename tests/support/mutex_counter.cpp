#include "mixsup/testing/mutex_counter.hpp"

#if defined(__SANITIZE_THREAD__)
#define MIXSUP_INTERPOSE_MUTEX 0
#else
#define MIXSUP_INTERPOSE_MUTEX 1
#endif

#if MIXSUP_INTERPOSE_MUTEX
#include <dlfcn.h>
#include <pthread.h>
#include <time.h>
#endif

namespace {
// initial-exec TLS of plain integers: reading it takes no lock and allocates nothing.
__attribute__((tls_model("initial-exec"))) thread_local bool t_counting = false;
__attribute__((tls_model("initial-exec"))) thread_local std::uint64_t t_locks = 0;

inline void count_lock() noexcept {
  if (t_counting) {
    ++t_locks;
  }
}
}  // namespace

namespace mixsup::testing {

bool mutex_counting_available() noexcept {
  return MIXSUP_INTERPOSE_MUTEX != 0;
}

CountMutexLocks::CountMutexLocks() noexcept {
  t_locks = 0;
  t_counting = true;
}

CountMutexLocks::~CountMutexLocks() {
  t_counting = false;
}

std::uint64_t CountMutexLocks::locks() const noexcept {
  return t_locks;
}

}  // namespace mixsup::testing

#if MIXSUP_INTERPOSE_MUTEX
namespace {

using LockFn = int (*)(pthread_mutex_t*);
using TimedLockFn = int (*)(pthread_mutex_t*, const struct timespec*);

// Resolved on first use. dlsym takes no pthread mutex of ours (the dynamic loader's locks are
// internal to glibc), so resolving inside the interposer cannot recurse. A relaxed atomic
// would do for the pointer, but two threads resolving at once store the same value.
template <typename Fn>
Fn resolve(Fn& cache, const char* name) noexcept {
  Fn fn = __atomic_load_n(&cache, __ATOMIC_ACQUIRE);
  if (fn == nullptr) {
    fn = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
    __atomic_store_n(&cache, fn, __ATOMIC_RELEASE);
  }
  return fn;
}

LockFn g_lock = nullptr;
LockFn g_trylock = nullptr;
TimedLockFn g_timedlock = nullptr;

// Resolve before main so the first lock in a test is not also the first dlsym.
__attribute__((constructor)) void resolve_early() {
  resolve(g_lock, "pthread_mutex_lock");
  resolve(g_trylock, "pthread_mutex_trylock");
  resolve(g_timedlock, "pthread_mutex_timedlock");
}

}  // namespace

extern "C" {
int pthread_mutex_lock(pthread_mutex_t* m) {
  count_lock();
  return resolve(g_lock, "pthread_mutex_lock")(m);
}
int pthread_mutex_trylock(pthread_mutex_t* m) {
  count_lock();
  return resolve(g_trylock, "pthread_mutex_trylock")(m);
}
int pthread_mutex_timedlock(pthread_mutex_t* m, const struct timespec* t) {
  count_lock();
  return resolve(g_timedlock, "pthread_mutex_timedlock")(m, t);
}
}  // extern "C"
#endif
