#include "mixsup/labels/label_set_file.hpp"

#include <charconv>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>

#include "mixsup/labels/error.hpp"

namespace mixsup::labels {
namespace {

using Json = nlohmann::ordered_json;

// The float as the shortest decimal that reads back to it, so files stay readable ("1.1", not
// "1.100000023841858"); the exact widening where that decimal would not come back bit for bit.
double json_float(float f) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, f);
  double d = 0.0;
  const auto back = std::from_chars(buf, res.ptr, d);
  if (res.ec == std::errc{} && back.ec == std::errc{} && static_cast<float>(d) == f) {
    return d;
  }
  return static_cast<double>(f);
}

Json floats(std::initializer_list<float> values) {
  Json a = Json::array();
  for (const float v : values) {
    a.push_back(json_float(v));
  }
  return a;
}

Json config_json(const LabelConfig& c) {
  Json boost = Json::object();
  for (std::size_t k = 0; k < c.boost.size(); ++k) {
    if (c.boost[k]) {
      boost[std::string(io::name(static_cast<io::ObjectClass>(k)))] = *c.boost[k];
    }
  }
  Json j;
  j["mode"] = std::string(name(c.mode));
  j["share"] = c.share;
  j["boost"] = std::move(boost);
  j["noise"] = static_cast<int>(c.noise);
  j["click_margin"] = json_float(c.clicks.margin);
  j["click_sigma"] = json_float(c.clicks.sigma);
  j["seed"] = c.seed;
  return j;
}

Json frame_json(const FrameLabels& f) {
  Json boxes = Json::array();
  for (const auto& b : f.boxes) {
    Json jb;
    if (b.object == kNoObject) {
      jb["object"] = nullptr;
    } else {
      jb["object"] = b.object;
    }
    jb["class"] = std::string(io::name(b.cls));
    jb["box"] = floats({b.box.x, b.box.y, b.box.z, b.box.l, b.box.w, b.box.h, b.box.yaw});
    if (b.is_pseudo()) {
      jb["pseudo"] = json_float(b.pseudo_score);
    }
    if (b.seconds) {
      jb["seconds"] = json_float(*b.seconds);
    }
    boxes.push_back(std::move(jb));
  }
  Json clusters = Json::array();
  for (const auto& c : f.clusters) {
    Json jc;
    if (c.object == kNoObject) {
      jc["object"] = nullptr;
    } else {
      jc["object"] = c.object;
    }
    jc["class"] = std::string(io::name(c.cls));
    jc["centre"] = floats({c.centre.x, c.centre.y, c.centre.z});
    jc["radius"] = json_float(c.radius);
    jc["points"] = c.point_ids;
    if (c.seconds) {
      jc["seconds"] = json_float(*c.seconds);
    }
    clusters.push_back(std::move(jc));
  }
  Json j;
  j["id"] = f.frame_id;
  j["objects"] = f.num_objects;
  j["skipped_empty"] = f.skipped_empty;
  j["dropped"] = f.dropped_clusters;
  j["boxes"] = std::move(boxes);
  j["clusters"] = std::move(clusters);
  return j;
}

// Reads typed values and names the key path of anything missing or mistyped.
class Reader {
 public:
  explicit Reader(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what) const {
    throw LabelError(source_ + ": key '" + path + "' " + what);
  }

  const Json& at(const Json& obj, const std::string& path, const char* key) const {
    const std::string full = path.empty() ? std::string(key) : path + "." + key;
    if (!obj.is_object()) {
      fail(path, "must be an object, got " + std::string(obj.type_name()));
    }
    const auto it = obj.find(key);
    if (it == obj.end()) {
      throw LabelError(source_ + ": missing key '" + full + "'");
    }
    return *it;
  }

  const Json& typed(const Json& v, const std::string& path, bool ok, const char* want) const {
    if (!ok) {
      fail(path, std::string("must be ") + want + ", got " + v.type_name());
    }
    return v;
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }
  static std::string index(const std::string& path, std::size_t i) {
    return path + "[" + std::to_string(i) + "]";
  }

  std::string string(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = at(obj, path, key);
    return typed(v, join(path, key), v.is_string(), "a string").get<std::string>();
  }
  double number(const Json& v, const std::string& path) const {
    return typed(v, path, v.is_number(), "a number").get<double>();
  }
  double number(const Json& obj, const std::string& path, const char* key) const {
    return number(at(obj, path, key), join(path, key));
  }
  std::uint64_t unsigned_int(const Json& v, const std::string& path, std::uint64_t max) const {
    typed(v, path, v.is_number_unsigned(), "an unsigned integer");
    const auto u = v.get<std::uint64_t>();
    if (u > max) {
      fail(path, "must be at most " + std::to_string(max) + ", got " + std::to_string(u));
    }
    return u;
  }
  std::uint64_t unsigned_int(const Json& obj, const std::string& path, const char* key,
                             std::uint64_t max) const {
    return unsigned_int(at(obj, path, key), join(path, key), max);
  }
  std::uint32_t u32(const Json& obj, const std::string& path, const char* key) const {
    return static_cast<std::uint32_t>(
        unsigned_int(obj, path, key, std::numeric_limits<std::uint32_t>::max()));
  }
  const Json& array(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = at(obj, path, key);
    return typed(v, join(path, key), v.is_array(), "an array");
  }
  const Json& object(const Json& obj, const std::string& path, const char* key) const {
    const Json& v = at(obj, path, key);
    return typed(v, join(path, key), v.is_object(), "an object");
  }
  std::vector<float> floats(const Json& obj, const std::string& path, const char* key,
                            std::size_t n) const {
    const Json& a = array(obj, path, key);
    const std::string p = join(path, key);
    if (a.size() != n) {
      fail(p, "must hold " + std::to_string(n) + " numbers, holds " + std::to_string(a.size()));
    }
    std::vector<float> out;
    for (std::size_t i = 0; i < n; ++i) {
      out.push_back(static_cast<float>(number(a[i], index(p, i))));
    }
    return out;
  }
  io::ObjectClass cls(const Json& obj, const std::string& path) const {
    const std::string s = string(obj, path, "class");
    const auto type = io::parse_object_type(s);
    const auto c = type ? io::label_class(*type) : std::nullopt;
    if (!c) {
      fail(join(path, "class"), "must be Car, Pedestrian or Cyclist, got '" + s + "'");
    }
    return *c;
  }

 private:
  std::string source_;
};

// The optional seconds a person spent on a label (written by `mixsup annotate` only).
std::optional<float> read_seconds(const Reader& r, const Json& label, const std::string& path) {
  if (!label.is_object() || !label.contains("seconds")) {
    return std::nullopt;
  }
  const double s = r.number(label, path, "seconds");
  if (!(s >= 0.0 && s < 1e7)) {
    r.fail(path + ".seconds", "must be a duration in [0, 1e7) seconds, got " + std::to_string(s));
  }
  return static_cast<float>(s);
}

LabelConfig read_config(const Reader& r, const Json& root) {
  const std::string p = "config";
  const Json& j = r.object(root, "", "config");
  LabelConfig c;
  const std::string mode = r.string(j, p, "mode");
  const auto m = parse_budget_mode(mode);
  if (!m) {
    r.fail(p + ".mode",
           "must be box_share, frame_share, all_boxes or all_clusters, got '" + mode + "'");
  }
  c.mode = *m;
  c.share = r.number(j, p, "share");
  const Json& boost = r.object(j, p, "boost");
  for (const auto& [key, value] : boost.items()) {
    const auto type = io::parse_object_type(key);
    const auto cls = type ? io::label_class(*type) : std::nullopt;
    if (!cls) {
      r.fail(p + ".boost", "names '" + key + "', not Car, Pedestrian or Cyclist");
    }
    c.boost[static_cast<std::size_t>(*cls)] = r.number(value, p + ".boost." + key);
  }
  c.noise = static_cast<ClusterNoise>(r.unsigned_int(j, p, "noise", 3));
  c.clicks.margin = static_cast<float>(r.number(j, p, "click_margin"));
  c.clicks.sigma = static_cast<float>(r.number(j, p, "click_sigma"));
  c.seed = r.unsigned_int(j, p, "seed", std::numeric_limits<std::uint64_t>::max());
  return c;
}

FrameLabels read_frame(const Reader& r, const Json& j, const std::string& p) {
  FrameLabels f;
  f.frame_id = r.string(j, p, "id");
  f.num_objects = r.u32(j, p, "objects");
  f.skipped_empty = r.u32(j, p, "skipped_empty");
  const Json& dropped = r.array(j, p, "dropped");
  for (std::size_t i = 0; i < dropped.size(); ++i) {
    f.dropped_clusters.push_back(static_cast<std::uint32_t>(r.unsigned_int(
        dropped[i], Reader::index(p + ".dropped", i), std::numeric_limits<std::uint32_t>::max())));
  }
  const Json& boxes = r.array(j, p, "boxes");
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const std::string bp = Reader::index(p + ".boxes", i);
    BoxLabel b;
    // null: a box drawn where there is no ground truth (mixsup annotate on unlabelled data).
    b.object = r.at(boxes[i], bp, "object").is_null() ? kNoObject : r.u32(boxes[i], bp, "object");
    b.cls = r.cls(boxes[i], bp);
    const auto v = r.floats(boxes[i], bp, "box", 7);
    b.box = {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
    if (const auto e = geometry::check_box(b.box); e != geometry::BoxError::none) {
      r.fail(bp + ".box", "is not a valid box: " + std::string(geometry::describe(e)));
    }
    if (boxes[i].is_object() && boxes[i].contains("pseudo")) {
      const double score = r.number(boxes[i], bp, "pseudo");
      if (!(score > 0.0 && score <= 1.0)) {
        r.fail(bp + ".pseudo", "must be a score in (0, 1], got " + std::to_string(score));
      }
      b.pseudo_score = static_cast<float>(score);
    }
    b.seconds = read_seconds(r, boxes[i], bp);
    f.boxes.push_back(b);
  }
  const Json& clusters = r.array(j, p, "clusters");
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const std::string cp = Reader::index(p + ".clusters", i);
    ClusterLabel c;
    // null: an automatic cluster that names no ground-truth object.
    c.object =
        r.at(clusters[i], cp, "object").is_null() ? kNoObject : r.u32(clusters[i], cp, "object");
    c.cls = r.cls(clusters[i], cp);
    const auto centre = r.floats(clusters[i], cp, "centre", 3);
    c.centre = {centre[0], centre[1], centre[2]};
    c.radius = static_cast<float>(r.number(clusters[i], cp, "radius"));
    const Json& ids = r.array(clusters[i], cp, "points");
    if (ids.empty()) {
      r.fail(cp + ".points", "must not be empty");
    }
    c.point_ids.reserve(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const auto id = static_cast<std::uint32_t>(r.unsigned_int(
          ids[k], Reader::index(cp + ".points", k), std::numeric_limits<std::uint32_t>::max()));
      if (!c.point_ids.empty() && id <= c.point_ids.back()) {
        r.fail(Reader::index(cp + ".points", k), "must be greater than the id before it");
      }
      c.point_ids.push_back(id);
    }
    c.seconds = read_seconds(r, clusters[i], cp);
    f.clusters.push_back(std::move(c));
  }
  return f;
}

void check_summary(const Reader& r, const Json& root, const LabelSet& set) {
  const Json& s = r.object(root, "", "summary");
  std::size_t dropped = 0;
  for (const auto& f : set.frames) {
    dropped += f.dropped_clusters.size();
  }
  const std::pair<const char*, std::size_t> counts[] = {
      {"frames", set.frames.size()},    {"objects", set.num_objects()}, {"boxes", set.num_boxes()},
      {"clusters", set.num_clusters()}, {"dropped", dropped},
  };
  for (const auto& [key, have] : counts) {
    const auto want = r.unsigned_int(s, "summary", key, std::numeric_limits<std::uint64_t>::max());
    if (want != have) {
      r.fail(std::string("summary.") + key, "says " + std::to_string(want) +
                                                " but the frames hold " + std::to_string(have) +
                                                " (truncated or edited file?)");
    }
  }
  // Written only by self-training, so files without pseudo boxes stay as they always were.
  const std::uint64_t pseudo =
      s.contains("pseudo_boxes")
          ? r.unsigned_int(s, "summary", "pseudo_boxes", std::numeric_limits<std::uint64_t>::max())
          : 0;
  if (pseudo != set.num_pseudo_boxes()) {
    r.fail("summary.pseudo_boxes", "says " + std::to_string(pseudo) + " but the frames hold " +
                                       std::to_string(set.num_pseudo_boxes()) +
                                       " (truncated or edited file?)");
  }
}

}  // namespace

std::string label_set_to_json(const LabelSet& set) {
  Json summary;
  std::size_t dropped = 0;
  for (const auto& f : set.frames) {
    dropped += f.dropped_clusters.size();
  }
  summary["frames"] = set.frames.size();
  summary["objects"] = set.num_objects();
  summary["boxes"] = set.num_boxes();
  summary["clusters"] = set.num_clusters();
  summary["dropped"] = dropped;
  if (const std::size_t pseudo = set.num_pseudo_boxes(); pseudo > 0) {
    summary["pseudo_boxes"] = pseudo;
  }
  summary["cost"] = annotation_cost(set);
  // One frame per line: the file stays diffable and greppable while point-id lists stay compact.
  std::ostringstream out;
  out << "{\n  \"format\": " << Json(std::string(kLabelSetFormat)).dump()
      << ",\n  \"version\": " << kLabelSetVersion
      << ",\n  \"dataset\": " << Json(set.dataset).dump()
      << ",\n  \"config\": " << config_json(set.config).dump();
  // Written only for automatic clusters, so human label sets stay as they always were.
  if (set.cluster_cost != kClusterCost) {
    out << ",\n  \"cluster_cost\": " << Json(set.cluster_cost).dump();
  }
  out << ",\n  \"summary\": " << summary.dump() << ",\n  \"frames\": [";
  for (std::size_t f = 0; f < set.frames.size(); ++f) {
    out << (f == 0 ? "\n    " : ",\n    ") << frame_json(set.frames[f]).dump();
  }
  out << "\n  ]\n}\n";
  return out.str();
}

LabelSet label_set_from_json(std::string_view text, std::string_view source) {
  const Reader r(source);
  Json root;
  try {
    root = Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    throw LabelError(std::string(source) + ": not valid JSON: " + e.what());
  }
  if (!root.is_object()) {
    throw LabelError(std::string(source) + ": a label-set file must hold a JSON object, got " +
                     root.type_name());
  }
  if (r.string(root, "", "format") != kLabelSetFormat) {
    r.fail("format", "must be '" + std::string(kLabelSetFormat) + "'");
  }
  const auto version = r.unsigned_int(root, "", "version", std::numeric_limits<int>::max());
  if (version != static_cast<std::uint64_t>(kLabelSetVersion)) {
    r.fail("version", "is " + std::to_string(version) + "; this build reads version " +
                          std::to_string(kLabelSetVersion));
  }
  LabelSet set;
  set.dataset = r.string(root, "", "dataset");
  set.config = read_config(r, root);
  if (root.contains("cluster_cost")) {
    set.cluster_cost = r.number(root, "", "cluster_cost");
    if (!(set.cluster_cost >= 0.0 && set.cluster_cost <= 1.0)) {
      r.fail("cluster_cost", "must be in [0, 1], got " + std::to_string(set.cluster_cost));
    }
  }
  try {
    validate(set.config);
  } catch (const LabelError& e) {
    throw LabelError(std::string(source) + ": " + e.what());
  }
  const Json& frames = r.array(root, "", "frames");
  set.frames.reserve(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    set.frames.push_back(read_frame(r, frames[i], Reader::index("frames", i)));
  }
  check_summary(r, root, set);
  return set;
}

void write_label_set(const std::filesystem::path& path, const LabelSet& set) {
  const std::string text = label_set_to_json(set);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw LabelError(path.string() + ": cannot open for writing");
  }
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) {
    throw LabelError(path.string() + ": write failed");
  }
}

LabelSet read_label_set(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw LabelError(path.string() + ": cannot open label-set file");
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) {
    throw LabelError(path.string() + ": read failed");
  }
  return label_set_from_json(buf.str(), path.string());
}

}  // namespace mixsup::labels
