#include "thread_setup.hpp"

#include <cstdio>
#include <cstring>
#include <pthread.h>
#include <sched.h>

namespace mixsup::node {

bool setup_this_thread(const char* name, int cpu, bool realtime, int priority) noexcept {
  // Named, so top -H, perf and /proc/<pid>/task/*/comm tell the node's threads apart.
  char thread_name[16];
  std::snprintf(thread_name, sizeof thread_name, "mixsup-%s", name);
  (void)pthread_setname_np(pthread_self(), thread_name);
  bool ok = true;
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(cpu), &set);
    if (const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set); rc != 0) {
      std::fprintf(stderr, "mixsup-node: cannot pin the %s thread to cpu %d: %s\n", name, cpu,
                   std::strerror(rc));
      ok = false;
    }
  }
  if (realtime) {
    const sched_param param{priority};
    if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param); rc != 0) {
      std::fprintf(stderr, "mixsup-node: cannot run the %s thread SCHED_FIFO %d: %s\n", name,
                   priority, std::strerror(rc));
      ok = false;
    }
  }
  return ok;
}

}  // namespace mixsup::node
