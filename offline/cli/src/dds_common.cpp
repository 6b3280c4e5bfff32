#include "dds_common.hpp"

#include <atomic>
#include <csignal>
#include <stdexcept>

namespace mixsup::cli {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int /*signal*/) {
  g_stop.store(true);
}
}  // namespace

void check(const dds::DdsError& e, const char* what) {
  if (!e.ok()) {
    throw std::runtime_error(std::string(what) + ": " + e.message);
  }
}

DdsEndpoint open_endpoint(std::uint32_t domain, const dds_topic_descriptor_t* type,
                          std::string_view ros_topic) {
  DdsEndpoint ep;
  check(dds::Participant::create(domain, ep.participant), "DDS participant");
  check(dds::Topic::create(ep.participant, type, ros_topic, ep.topic), "DDS topic");
  return ep;
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() {
  return g_stop.load();
}

}  // namespace mixsup::cli
