#include "mixsup/model/config_json.hpp"

#include <array>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

namespace mixsup::model {
namespace {

using nlohmann::json;

// io::ObjectClass order, as the size prior is indexed.
constexpr std::array<const char*, detectors::kNumClasses> kClassNames = {"car", "pedestrian",
                                                                         "cyclist"};

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads the fields of one object, remembering which it saw so unknown ones can be refused.
class Fields {
 public:
  Fields(const json& object, std::string path) : object_(object), path_(std::move(path)) {
    if (!object_.is_object()) {
      throw ConfigError(path_ + ": expected an object");
    }
  }
  template <typename T>
  void get(const char* key, T& value) {
    seen_.insert(key);
    const auto it = object_.find(key);
    if (it == object_.end()) {
      return;  // default
    }
    const std::string where = path_ + "." + key;
    if constexpr (std::is_same_v<T, bool>) {
      if (!it->is_boolean()) {
        throw ConfigError(where + ": expected true or false");
      }
      value = it->template get<bool>();
    } else if constexpr (std::is_same_v<T, float>) {
      if (!it->is_number()) {
        throw ConfigError(where + ": expected a number");
      }
      value = it->template get<float>();
    } else {
      if (!it->is_number_integer()) {
        throw ConfigError(where + ": expected an integer");
      }
      const auto v = it->template get<std::int64_t>();
      if (v < INT32_MIN || v > INT32_MAX) {
        throw ConfigError(where + ": out of range");
      }
      value = static_cast<T>(v);
    }
  }
  template <typename T, std::size_t N>
  void get_array(const char* key, std::array<T, N>& values) {
    seen_.insert(key);
    const auto it = object_.find(key);
    if (it == object_.end()) {
      return;
    }
    const std::string where = path_ + "." + key;
    if (!it->is_array() || it->size() != N) {
      throw ConfigError(where + ": expected an array of " + std::to_string(N));
    }
    for (std::size_t i = 0; i < N; ++i) {
      const json wrapped = {{"v", (*it)[i]}};
      Fields one(wrapped, where + "[" + std::to_string(i) + "]");
      one.get("v", values[i]);
    }
  }
  const json* raw(const char* key) {
    seen_.insert(key);
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  void finish() const {
    for (const auto& [key, value] : object_.items()) {
      if (seen_.count(key) == 0) {
        throw ConfigError(path_ + ": unknown field \"" + key + "\"");
      }
    }
  }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  const json& object_;
  std::string path_;
  std::set<std::string> seen_;
};

void read(const json& j, MissingSizePrior missing_prior, detectors::Config& c) {
  Fields top(j, "config");
  static const json kEmpty = json::object();
  const auto sub = [&](const char* key) -> const json& {
    const json* v = top.raw(key);
    return v != nullptr ? *v : kEmpty;
  };
  if (const json* a = top.raw("architecture"); a != nullptr) {
    if (*a == detectors::kCenterPointPillar) {
      c.architecture = detectors::Architecture::centerpoint_pillar;
    } else if (*a == detectors::kAnchorPillar) {
      c.architecture = detectors::Architecture::anchor_pillar;
    } else {
      throw ConfigError("architecture: expected \"centerpoint-pillar\" or \"anchor-pillar\"");
    }
  }
  Fields g(sub("grid"), "grid");
  g.get("x_min", c.grid.x_min);
  g.get("x_max", c.grid.x_max);
  g.get("y_min", c.grid.y_min);
  g.get("y_max", c.grid.y_max);
  g.get("z_min", c.grid.z_min);
  g.get("z_max", c.grid.z_max);
  g.get("pillar", c.grid.pillar);
  g.finish();
  Fields pf(sub("point_features"), "point_features");
  pf.get("absolute_xy", c.point_features.absolute_xy);
  pf.finish();
  Fields sensor(sub("sensor"), "sensor");
  sensor.get("mount_height", c.sensor.mount_height);
  sensor.finish();
  Fields k(sub("capacity"), "capacity");
  k.get("max_points", c.capacity.max_points);
  k.get("max_pillars", c.capacity.max_pillars);
  k.finish();
  Fields b(sub("backbone"), "backbone");
  b.get("pfn_channels", c.backbone.pfn_channels);
  b.get_array("channels", c.backbone.channels);
  b.get_array("convs", c.backbone.convs);
  b.get("up_channels", c.backbone.up_channels);
  b.get("head_channels", c.backbone.head_channels);
  b.get("box_head_channels", c.backbone.box_head_channels);
  b.get("direction_bins", c.backbone.direction_bins);
  b.get("bn_momentum", c.backbone.bn_momentum);
  b.finish();
  Fields d(sub("decode"), "decode");
  d.get("score_threshold", c.decode.score_threshold);
  d.get("pre_max", c.decode.pre_max);
  d.get("post_max", c.decode.post_max);
  if (const json* nms = d.raw("nms"); nms != nullptr) {
    if (*nms == "circle") {
      c.decode.nms = detectors::NmsKind::circle;
    } else if (*nms == "rotated") {
      c.decode.nms = detectors::NmsKind::rotated;
    } else {
      throw ConfigError("decode.nms: expected \"circle\" or \"rotated\"");
    }
  }
  d.get("nms_iou", c.decode.nms_iou);
  d.get_array("circle_radius", c.decode.circle_radius);
  if (missing_prior == MissingSizePrior::unit_prior) {
    c.decode.size_prior = detectors::kUnitSizePrior;
  }
  if (const json* prior = d.raw("size_prior"); prior != nullptr) {
    Fields p(*prior, "decode.size_prior");
    for (std::size_t cls = 0; cls < kClassNames.size(); ++cls) {
      if (p.raw(kClassNames[cls]) == nullptr) {
        throw ConfigError(std::string("decode.size_prior: missing \"") + kClassNames[cls] + "\"");
      }
      p.get_array(kClassNames[cls], c.decode.size_prior[cls]);
    }
    p.finish();
  }
  d.finish();
  // Present only for a two-stage model: its presence switches the second stage on.
  if (const json* refine = top.raw("refine"); refine != nullptr) {
    detectors::Refine& r = c.refine;
    r.enabled = true;
    Fields f(*refine, "refine");
    f.get("proposals", r.proposals);
    f.get("grid", r.grid);
    f.get("max_points", r.max_points);
    f.get("point_channels", r.point_channels);
    f.get("hidden", r.hidden);
    f.get("region_scale", r.region_scale);
    f.finish();
  }
  top.finish();
}

}  // namespace

std::string config_to_json(const detectors::Config& c) {
  json j = {
      {"grid",
       {{"x_min", c.grid.x_min},
        {"x_max", c.grid.x_max},
        {"y_min", c.grid.y_min},
        {"y_max", c.grid.y_max},
        {"z_min", c.grid.z_min},
        {"z_max", c.grid.z_max},
        {"pillar", c.grid.pillar}}},
      {"capacity",
       {{"max_points", c.capacity.max_points}, {"max_pillars", c.capacity.max_pillars}}},
      {"backbone",
       {{"pfn_channels", c.backbone.pfn_channels},
        {"channels", c.backbone.channels},
        {"convs", c.backbone.convs},
        {"up_channels", c.backbone.up_channels},
        {"head_channels", c.backbone.head_channels},
        {"box_head_channels", c.backbone.box_head_channels},
        {"bn_momentum", c.backbone.bn_momentum}}},
      {"decode",
       {{"score_threshold", c.decode.score_threshold},
        {"pre_max", c.decode.pre_max},
        {"post_max", c.decode.post_max},
        {"nms", c.decode.nms == detectors::NmsKind::circle ? "circle" : "rotated"},
        {"nms_iou", c.decode.nms_iou},
        {"circle_radius", c.decode.circle_radius},
        {"size_prior",
         {{kClassNames[0], c.decode.size_prior[0]},
          {kClassNames[1], c.decode.size_prior[1]},
          {kClassNames[2], c.decode.size_prior[2]}}}}},
  };
  // Written only when on, so the configs of models without it keep their bytes.
  if (c.backbone.direction_bins != 0) {
    j["backbone"]["direction_bins"] = c.backbone.direction_bins;
  }
  // Likewise only for anchor-pillar: an absent field is centerpoint-pillar.
  if (c.architecture != detectors::Architecture::centerpoint_pillar) {
    j["architecture"] = std::string(detectors::architecture_name(c.architecture));
  }
  // Likewise only when off: PointPillars' decoration, which a config without it means.
  if (!c.point_features.absolute_xy) {
    j["point_features"]["absolute_xy"] = false;
  }
  // Likewise only for a two-stage model.
  if (c.refine.enabled) {
    const detectors::Refine& r = c.refine;
    j["refine"] = {{"proposals", r.proposals},   {"grid", r.grid},
                   {"max_points", r.max_points}, {"point_channels", r.point_channels},
                   {"hidden", r.hidden},         {"region_scale", r.region_scale}};
  }
  // Likewise only when not KITTI's 1.73 m, which a config without it means.
  if (c.sensor.mount_height != detectors::SensorFrame{}.mount_height) {
    j["sensor"]["mount_height"] = c.sensor.mount_height;
  }
  return j.dump(2);
}

std::string config_from_json(std::string_view text, detectors::Config& out,
                             MissingSizePrior missing_prior) noexcept {
  try {
    const json j = json::parse(text);
    detectors::Config c;
    read(j, missing_prior, c);
    if (const std::string_view problem = detectors::validate(c); !problem.empty()) {
      return std::string(problem);
    }
    out = c;
    return {};
  } catch (const json::exception& e) {
    return std::string("not JSON: ") + e.what();
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace mixsup::model
