#pragma once
// What replay and listen share: a participant with one topic, DDS errors as exceptions (this is
// offline code), and a SIGINT / SIGTERM flag so both stop cleanly and print their summary.

#include <string>
#include <string_view>

#include "mixsup/dds/entities.hpp"

namespace mixsup::cli {

struct DdsEndpoint {
  dds::Participant participant;
  dds::Topic topic;
};

// Throws std::runtime_error("<what>: <Cyclone's reason>") when e is an error.
void check(const dds::DdsError& e, const char* what);
[[nodiscard]] DdsEndpoint open_endpoint(std::uint32_t domain, const dds_topic_descriptor_t* type,
                                        std::string_view ros_topic);

void install_stop_handlers();
[[nodiscard]] bool stop_requested();

}  // namespace mixsup::cli
