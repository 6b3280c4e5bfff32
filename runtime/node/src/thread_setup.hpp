#pragma once
// Pinning and real-time priority for the node's threads (start-up, on the thread itself).

namespace mixsup::node {

// cpu >= 0: pin the calling thread to that core; realtime: SCHED_FIFO at `priority`. Returns
// false (after one line on stderr naming the thread) when either request is refused.
bool setup_this_thread(const char* name, int cpu, bool realtime, int priority) noexcept;

}  // namespace mixsup::node
