#pragma once
// Thin RAII owners of Cyclone DDS entities: move-only, errors as values (never thrown). The
// message of a DdsError is filled only when something failed, so a successful call on the
// data path allocates nothing here (Cyclone itself may: see README.md).

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include <dds/dds.h>

namespace mixsup::dds {

struct DdsError {
  int code = DDS_RETCODE_OK;  // a DDS_RETCODE_* value; 0 when all went well
  std::string message;        // what failed and why; empty on success
  [[nodiscard]] bool ok() const noexcept { return code == DDS_RETCODE_OK; }
};

// Cyclone's default domain (its configuration comes from CYCLONEDDS_URI).
inline constexpr std::uint32_t kDefaultDomain = std::numeric_limits<std::uint32_t>::max();

// An entity handle deleted on destruction. The base of the classes below.
class Entity {
 public:
  Entity() noexcept = default;
  explicit Entity(dds_entity_t handle) noexcept : handle_(handle) {}
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept;
  Entity& operator=(Entity&& other) noexcept;
  ~Entity();

  [[nodiscard]] dds_entity_t handle() const noexcept { return handle_; }
  [[nodiscard]] bool valid() const noexcept { return handle_ > 0; }
  void reset() noexcept;  // deletes the entity (and, in Cyclone, its children)
  void adopt(dds_entity_t handle) noexcept;

 private:
  dds_entity_t handle_ = 0;
};

class Participant : public Entity {
 public:
  // domain == kDefaultDomain picks Cyclone's default domain.
  [[nodiscard]] static DdsError create(std::uint32_t domain, Participant& out);
};

// The QoS mixsup uses on both ends. Keep-last `depth`, volatile, XCDR1 only (what ROS 2 with
// rmw_cyclonedds offers and asks for). Reliable writers block at most kMaxBlockingMs when the
// history is full of unacknowledged samples.
struct QosSpec {
  bool reliable = true;
  std::int32_t depth = 1;
};
inline constexpr std::int64_t kMaxBlockingMs = 100;

class Topic : public Entity {
 public:
  // ros_topic is a ROS 2 name ("/points" or "points"); the DDS topic is "rt/points".
  [[nodiscard]] static DdsError create(Participant& participant, const dds_topic_descriptor_t* type,
                                       std::string_view ros_topic, Topic& out);
  [[nodiscard]] static std::string dds_topic_name(std::string_view ros_topic);
};

class Writer : public Entity {
 public:
  [[nodiscard]] static DdsError create(Participant& participant, Topic& topic, const QosSpec& qos,
                                       Writer& out);
  // Serialises and sends one sample. The message is filled only on failure.
  [[nodiscard]] DdsError write(const void* sample) noexcept;
  // Readers currently matched; a negative DDS_RETCODE_* on failure.
  [[nodiscard]] std::int32_t matched_readers() const noexcept;
};

class Reader : public Entity {
 public:
  [[nodiscard]] static DdsError create(Participant& participant, Topic& topic, const QosSpec& qos,
                                       Reader& out);
  // Blocks until a not-yet-read sample is there (true) or timeout_ns passes (false).
  [[nodiscard]] bool wait(std::int64_t timeout_ns) noexcept;
  // Takes one sample INTO *sample (Cyclone deserialises in place and keeps every sequence
  // buffer whose _maximum suffices). 1: taken (check info.valid_data: an invalid sample only
  // reports a state change such as "no writers left"), 0: nothing there, < 0: DDS_RETCODE_*.
  [[nodiscard]] int take_one(void* sample, dds_sample_info_t& info) noexcept;
  [[nodiscard]] std::int32_t matched_writers() const noexcept;

 private:
  // Destroyed before the reader (members go before the base). The read condition is the
  // reader's child and goes with it.
  Entity waitset_;
};

// The dds_qos_t a QosSpec stands for (the caller deletes it with dds_delete_qos), or nullptr
// when the spec is invalid (depth < 1).
[[nodiscard]] dds_qos_t* make_qos(const QosSpec& spec) noexcept;

}  // namespace mixsup::dds
