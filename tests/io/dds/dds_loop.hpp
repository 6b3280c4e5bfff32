#pragma once
// A writer and a reader of one type on one participant, matched, for the loopback tests.

#include <chrono>
#include <string>
#include <thread>
#include <unistd.h>

#include <gtest/gtest.h>

#include "mixsup/dds/entities.hpp"

namespace mixsup::dds::testing {

// A domain and topic of this process's own, so parallel test processes do not hear each other.
inline std::uint32_t test_domain() {
  return 100 + static_cast<std::uint32_t>(getpid()) % 100;
}
inline std::string test_topic(const char* base) {
  return "/mixsup_test/" + std::string(base) + "_" + std::to_string(getpid());
}

struct Loop {
  Participant participant;
  Topic topic;
  Writer writer;
  Reader reader;

  // Returns an empty string or what failed.
  std::string open(const dds_topic_descriptor_t* type, const char* base, QosSpec qos) {
    for (DdsError e : {Participant::create(test_domain(), participant),
                       Topic::create(participant, type, test_topic(base), topic),
                       Writer::create(participant, topic, qos, writer),
                       Reader::create(participant, topic, qos, reader)}) {
      if (!e.ok()) {
        return e.message;
      }
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (writer.matched_readers() < 1 || reader.matched_writers() < 1) {
      if (std::chrono::steady_clock::now() > deadline) {
        return "writer and reader did not match within 5 s";
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return {};
  }

  // Takes one valid sample into *sample within 5 s.
  bool take_valid(void* sample) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (std::chrono::steady_clock::now() < deadline) {
      if (!reader.wait(100'000'000)) {
        continue;
      }
      dds_sample_info_t info{};
      while (reader.take_one(sample, info) == 1) {
        if (info.valid_data) {
          return true;
        }
      }
    }
    return false;
  }
};

}  // namespace mixsup::dds::testing
