#pragma once
// Whether a test process can start threads. Native builds can. Under qemu-user (the aarch64
// test run) it depends on the host: qemu 7.2 on this project's build VMs (kernel 6.18) hangs
// when a guest creates its first thread (even std::thread([] {}).join() never returns), so an
// emulated build probes once in a child process. Tests then skip what needs threads, or run
// with one thread where the numbers do not depend on the thread count.

#include <gtest/gtest.h>

#if defined(MIXSUP_TESTS_EMULATED)
#include <csignal>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#endif

namespace mixsup::testing {

inline bool threads_work() {
#if defined(MIXSUP_TESTS_EMULATED)
  static const bool works = [] {
    const pid_t pid = fork();
    if (pid == 0) {
      std::thread t([] {});
      t.join();
      _exit(0);
    }
    if (pid < 0) {
      return false;
    }
    for (int i = 0; i < 300; ++i) {  // 3 s
      int status = 0;
      if (waitpid(pid, &status, WNOHANG) == pid) {
        return WIFEXITED(status) && WEXITSTATUS(status) == 0;
      }
      usleep(10'000);
    }
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    return false;
  }();
  return works;
#else
  return true;
#endif
}

// `wanted` threads where threads can start, else 1: for code whose results must not depend on
// the thread count.
inline int usable_threads(int wanted = 2) {
  return threads_work() ? wanted : 1;
}

}  // namespace mixsup::testing

// First statement of a test that cannot run without a second thread.
#define MIXSUP_REQUIRE_THREADS()                                                         \
  if (!::mixsup::testing::threads_work()) {                                              \
    GTEST_SKIP() << "this emulator cannot start threads (qemu-user hangs on this host)"; \
  }
