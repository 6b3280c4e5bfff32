#include "mixsup/dds/entities.hpp"

#include <utility>

namespace mixsup::dds {
namespace {

DdsError failure(int code, std::string_view what) {
  DdsError error;
  error.code = code < 0 ? code : DDS_RETCODE_ERROR;
  error.message = std::string(what) + ": " + dds_strretcode(error.code);
  return error;
}

}  // namespace

Entity::Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = std::exchange(other.handle_, 0);
  }
  return *this;
}

Entity::~Entity() {
  reset();
}

void Entity::reset() noexcept {
  if (handle_ > 0) {
    // A child of an already deleted participant reports "already deleted": nothing to do.
    (void)dds_delete(handle_);
  }
  handle_ = 0;
}

void Entity::adopt(dds_entity_t handle) noexcept {
  reset();
  handle_ = handle;
}

dds_qos_t* make_qos(const QosSpec& spec) noexcept {
  if (spec.depth < 1) {
    return nullptr;
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, spec.depth);
  if (spec.reliable) {
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(kMaxBlockingMs));
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  }
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  // ROS 2 (rmw_cyclonedds) speaks XCDR1 only; a writer offering XCDR2 would not match it.
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  return qos;
}

DdsError Participant::create(std::uint32_t domain, Participant& out) {
  const dds_domainid_t id = domain == kDefaultDomain ? DDS_DOMAIN_DEFAULT : domain;
  const dds_entity_t handle = dds_create_participant(id, nullptr, nullptr);
  if (handle < 0) {
    return failure(handle, "dds_create_participant(domain " + std::to_string(domain) + ")");
  }
  out.adopt(handle);
  return {};
}

std::string Topic::dds_topic_name(std::string_view ros_topic) {
  if (!ros_topic.empty() && ros_topic.front() == '/') {
    ros_topic.remove_prefix(1);
  }
  return "rt/" + std::string(ros_topic);
}

DdsError Topic::create(Participant& participant, const dds_topic_descriptor_t* type,
                       std::string_view ros_topic, Topic& out) {
  if (type == nullptr) {
    return failure(DDS_RETCODE_BAD_PARAMETER, "Topic::create: no type descriptor");
  }
  const std::string name = dds_topic_name(ros_topic);
  if (name.size() == 3) {
    return failure(DDS_RETCODE_BAD_PARAMETER, "Topic::create: empty topic name");
  }
  const dds_entity_t handle =
      dds_create_topic(participant.handle(), type, name.c_str(), nullptr, nullptr);
  if (handle < 0) {
    return failure(handle, "dds_create_topic(" + name + ", " + type->m_typename + ")");
  }
  out.adopt(handle);
  return {};
}

DdsError Writer::create(Participant& participant, Topic& topic, const QosSpec& qos, Writer& out) {
  dds_qos_t* q = make_qos(qos);
  if (q == nullptr) {
    return failure(DDS_RETCODE_BAD_PARAMETER,
                   "Writer::create: history depth " + std::to_string(qos.depth) + " < 1");
  }
  const dds_entity_t handle = dds_create_writer(participant.handle(), topic.handle(), q, nullptr);
  dds_delete_qos(q);
  if (handle < 0) {
    return failure(handle, "dds_create_writer");
  }
  out.adopt(handle);
  return {};
}

DdsError Writer::write(const void* sample) noexcept {
  const dds_return_t rc = dds_write(handle(), sample);
  if (rc == DDS_RETCODE_OK) {
    return {};
  }
  DdsError error;
  error.code = rc;
  try {
    error.message = std::string("dds_write: ") + dds_strretcode(rc);
  } catch (...) {  // the code alone still says what failed
  }
  return error;
}

std::int32_t Writer::matched_readers() const noexcept {
  dds_publication_matched_status_t status{};
  const dds_return_t rc = dds_get_publication_matched_status(handle(), &status);
  return rc < 0 ? rc : static_cast<std::int32_t>(status.current_count);
}

DdsError Reader::create(Participant& participant, Topic& topic, const QosSpec& qos, Reader& out) {
  dds_qos_t* q = make_qos(qos);
  if (q == nullptr) {
    return failure(DDS_RETCODE_BAD_PARAMETER,
                   "Reader::create: history depth " + std::to_string(qos.depth) + " < 1");
  }
  Reader reader;
  reader.adopt(dds_create_reader(participant.handle(), topic.handle(), q, nullptr));
  dds_delete_qos(q);
  if (!reader.valid()) {
    const int rc = reader.handle();
    reader.adopt(0);
    return failure(rc, "dds_create_reader");
  }
  const dds_entity_t condition = dds_create_readcondition(
      reader.handle(), DDS_NOT_READ_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ANY_INSTANCE_STATE);
  if (condition < 0) {
    return failure(condition, "dds_create_readcondition");
  }
  reader.waitset_.adopt(dds_create_waitset(participant.handle()));
  if (!reader.waitset_.valid()) {
    const int rc = reader.waitset_.handle();
    reader.waitset_.adopt(0);
    return failure(rc, "dds_create_waitset");
  }
  const dds_return_t rc = dds_waitset_attach(reader.waitset_.handle(), condition, 0);
  if (rc < 0) {
    return failure(rc, "dds_waitset_attach");
  }
  out = std::move(reader);
  return {};
}

bool Reader::wait(std::int64_t timeout_ns) noexcept {
  const dds_return_t rc = dds_waitset_wait(waitset_.handle(), nullptr, 0, timeout_ns);
  return rc > 0;
}

int Reader::take_one(void* sample, dds_sample_info_t& info) noexcept {
  void* buffers[1] = {sample};
  return dds_take(handle(), buffers, &info, 1, 1);
}

std::int32_t Reader::matched_writers() const noexcept {
  dds_subscription_matched_status_t status{};
  const dds_return_t rc = dds_get_subscription_matched_status(handle(), &status);
  return rc < 0 ? rc : static_cast<std::int32_t>(status.current_count);
}

}  // namespace mixsup::dds
