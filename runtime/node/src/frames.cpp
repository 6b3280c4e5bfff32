#include "mixsup/node/frames.hpp"

#include <cmath>
#include <cstring>
#include <sstream>

namespace mixsup::node {

std::string parse_mount(std::string_view text, SensorMount& out) {
  std::istringstream in{std::string(text)};
  SensorMount m;
  if (!(in >> m.frame_id)) {
    return "expected \"FRAME X Y Z ROLL PITCH YAW\", got an empty mount";
  }
  double* values[] = {&m.x, &m.y, &m.z, &m.roll, &m.pitch, &m.yaw};
  for (double* v : values) {
    if (!(in >> *v) || !std::isfinite(*v)) {
      return "mount \"" + std::string(text) +
             "\": expected \"FRAME X Y Z ROLL PITCH YAW\" (metres, radians)";
    }
  }
  std::string extra;
  if (in >> extra) {
    return "mount \"" + std::string(text) + "\": unexpected \"" + extra + "\" after the yaw";
  }
  out = std::move(m);
  return {};
}

namespace {

// Rz(yaw) * Ry(pitch) * Rx(roll), row-major.
void rotation(const SensorMount& m, double r[9]) {
  const double cr = std::cos(m.roll), sr = std::sin(m.roll);
  const double cp = std::cos(m.pitch), sp = std::sin(m.pitch);
  const double cy = std::cos(m.yaw), sy = std::sin(m.yaw);
  const double v[9] = {cy * cp,
                       cy * sp * sr - sy * cr,
                       cy * sp * cr + sy * sr,
                       sy * cp,
                       sy * sp * sr + cy * cr,
                       sy * sp * cr - cy * sr,
                       -sp,
                       cp * sr,
                       cp * cr};
  for (int i = 0; i < 9; ++i) {
    r[i] = v[i];
  }
}

dds::PointTransform make(const double r[9], const double t[3]) {
  dds::PointTransform tf;
  double worst = 0.0;  // the largest move of a point within 1 km, bounded per entry
  for (int i = 0; i < 9; ++i) {
    tf.r[i] = static_cast<float>(r[i]);
    const double eye = (i % 4 == 0) ? 1.0 : 0.0;
    worst += std::abs(r[i] - eye) * 1000.0;
  }
  for (int i = 0; i < 3; ++i) {
    tf.t[i] = static_cast<float>(t[i]);
    worst += std::abs(t[i]);
  }
  tf.identity = worst < 1e-6;
  return tf;
}

}  // namespace

dds::PointTransform sensor_to_model(const SensorMount& m, double model_mount_height) {
  double r[9];
  rotation(m, r);
  const double t[3] = {m.x, m.y, m.z - model_mount_height};
  return make(r, t);
}

BoxTransform model_to_frame(const SensorMount* mount, double model_mount_height) {
  BoxTransform out;
  if (mount == nullptr) {
    const double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const double t[3] = {0.0, 0.0, model_mount_height};
    out.center = make(r, t);
  } else {
    // p_sensor = R^T (p_model + (0, 0, h) - t_mount).
    double r[9];
    rotation(*mount, r);
    const double rt[9] = {r[0], r[3], r[6], r[1], r[4], r[7], r[2], r[5], r[8]};
    const double d[3] = {-mount->x, -mount->y, model_mount_height - mount->z};
    const double t[3] = {rt[0] * d[0] + rt[1] * d[1] + rt[2] * d[2],
                         rt[3] * d[0] + rt[4] * d[1] + rt[5] * d[2],
                         rt[6] * d[0] + rt[7] * d[1] + rt[8] * d[2]};
    out.center = make(rt, t);
    out.yaw = static_cast<float>(-mount->yaw);
  }
  out.identity = out.center.identity && out.yaw == 0.0F;
  return out;
}

std::string FrameTable::add(std::string_view frame_id, const dds::PointTransform& transform) {
  if (frame_id.empty() || frame_id.size() > kMaxName) {
    return "frame id \"" + std::string(frame_id) + "\": 1 to " + std::to_string(kMaxName) +
           " characters";
  }
  for (std::size_t i = 0; i < count_; ++i) {
    if (name(i) == frame_id) {
      return "frame id \"" + std::string(frame_id) + "\" is given twice";
    }
  }
  if (count_ == kMaxFrames) {
    return "at most " + std::to_string(kMaxFrames) + " frames";
  }
  std::memcpy(names_[count_].data(), frame_id.data(), frame_id.size());
  names_[count_][frame_id.size()] = '\0';
  transforms_[count_] = transform;
  ++count_;
  return {};
}

const dds::PointTransform* FrameTable::find(const char* frame_id) const noexcept {
  if (frame_id == nullptr) {
    return nullptr;
  }
  for (std::size_t i = 0; i < count_; ++i) {
    if (std::strncmp(names_[i].data(), frame_id, kMaxName + 1) == 0) {
      return &transforms_[i];
    }
  }
  return nullptr;
}

}  // namespace mixsup::node
