#include "mixsup/annotate/session.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "mixsup/annotate/atomic_file.hpp"
#include "mixsup/annotate/error.hpp"
#include "mixsup/annotate/ground.hpp"
#include "mixsup/eval/result_files.hpp"
#include "mixsup/geometry/iou.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/labels/budget.hpp"
#include "mixsup/labels/label_set_file.hpp"
#include "mixsup/labels/truth.hpp"

namespace mixsup::annotate {
// Named, not anonymous: Session::State, a class with linkage, holds these types.
namespace session_detail {

using Json = nlohmann::json;

// A box label must overlap its true object at least this much in BEV to be that object's label.
constexpr float kMinMatchIou = 0.1F;

struct Annotation {
  std::uint64_t uid = 0;
  bool is_box = false;
  io::ObjectClass cls = io::ObjectClass::car;
  geometry::Box box{};
  std::vector<std::uint32_t> point_ids;
  float pseudo_score = 0.0F;  // kept from a resumed file
  std::optional<float> seconds;
  std::optional<std::uint32_t> object;      // the true object it labels, where there is truth
  std::optional<std::uint32_t> suggestion;  // the suggestion it was accepted from
};

enum class SuggestionState { open, accepted, rejected };

struct Suggestion {
  bool is_box = false;
  io::ObjectClass cls = io::ObjectClass::car;
  geometry::Box box{};
  std::vector<std::uint32_t> point_ids;
  float score = 1.0F;
  SuggestionState state = SuggestionState::open;
};

struct FrameState {
  std::string id;
  std::vector<io::Object> objects;  // ground truth rows (boxes), empty without label_2
  std::optional<io::Calib> calib;   // for a detector's result files
  std::vector<labels::ObjectRef> labellable;
  std::uint32_t skipped_empty = 0;
  std::vector<std::uint32_t> dropped;  // carried from a resumed file
  std::vector<Annotation> labels;
  std::vector<Suggestion> suggestions;
  std::vector<std::uint32_t> box_objects;  // budget: objects to box
  bool box_frame = false;                  // budget without truth: box this whole frame
  std::uint64_t revision = 0;
};

// The points of the frame last asked for, with what clusters and matching need of them.
struct LoadedFrame {
  io::Frame frame;
  std::vector<std::uint8_t> ground;
  std::unique_ptr<labels::FrameTruth> truth;
};

std::string_view state_name(SuggestionState s) {
  switch (s) {
    case SuggestionState::open:
      return "open";
    case SuggestionState::accepted:
      return "accepted";
    case SuggestionState::rejected:
      return "rejected";
  }
  return "open";
}

io::ObjectClass parse_class(const std::string& name) {
  const auto type = io::parse_object_type(name);
  const auto cls = type ? io::label_class(*type) : std::nullopt;
  if (!cls) {
    bad_request("class must be Car, Pedestrian or Cyclist, got '" + name + "'");
  }
  return *cls;
}

geometry::Box parse_box(const Json& j) {
  if (!j.is_array() || j.size() != 7) {
    bad_request("box must be 7 numbers [x, y, z, l, w, h, yaw]");
  }
  std::array<float, 7> v{};
  for (std::size_t i = 0; i < 7; ++i) {
    if (!j[i].is_number()) {
      bad_request("box must be 7 numbers [x, y, z, l, w, h, yaw]");
    }
    v[i] = j[i].get<float>();
  }
  const geometry::Box box{v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
  if (const auto e = geometry::check_box(box); e != geometry::BoxError::none) {
    bad_request("not a valid box: " + std::string(geometry::describe(e)));
  }
  return box;
}

Json box_json(const geometry::Box& b) {
  return Json::array({b.x, b.y, b.z, b.l, b.w, b.h, b.yaw});
}

}  // namespace session_detail
using namespace session_detail;  // NOLINT(google-build-using-namespace): this file's own helpers

struct Session::State {
  SessionOptions options;
  std::vector<FrameState> frames;
  std::unordered_map<std::string, std::size_t> index;
  bool has_truth = false;
  std::uint64_t next_uid = 1;
  std::unique_ptr<LoadedFrame> loaded;
  // Cluster labels with their centre and radius, so that saving never re-reads a frame.
  std::unordered_map<std::uint64_t, labels::ClusterLabel> cluster_cache;

  FrameState& frame(const std::string& id) {
    const auto it = index.find(id);
    if (it == index.end()) {
      not_found("no frame '" + id + "' in " + options.data.string());
    }
    return frames[it->second];
  }

  const LoadedFrame& load(const std::string& id) {
    (void)frame(id);
    if (!loaded || loaded->frame.id != id) {
      auto next = std::make_unique<LoadedFrame>();
      next->frame = kitti::read_frame(options.data, id);
      next->ground = ground_mask(next->frame.points);
      next->truth = std::make_unique<labels::FrameTruth>(next->frame);
      loaded = std::move(next);
    }
    return *loaded;
  }

  // The true object a label labels: of its class, not labelled already, the most of its
  // points in the cluster (or the largest BEV IoU with the box).
  void match(FrameState& f, Annotation& a) {
    a.object.reset();
    if (f.labellable.empty()) {
      return;
    }
    std::vector<std::uint8_t> used(f.objects.size(), 0);
    for (const auto& other : f.labels) {
      if (other.uid != a.uid && other.object) {
        used[*other.object] = 1;
      }
    }
    const LoadedFrame* lf = a.is_box ? nullptr : &load(f.id);
    double best = 0.0;
    for (const auto& ref : f.labellable) {
      if (ref.cls != a.cls || used[ref.object] != 0) {
        continue;
      }
      double score = 0.0;
      if (a.is_box) {
        const float iou = geometry::iou_bev(a.box, f.objects[ref.object].box);
        score = iou >= kMinMatchIou ? iou : 0.0;
      } else {
        for (const std::uint32_t id : a.point_ids) {
          score += lf->truth->contains(ref.object, id) ? 1.0 : 0.0;
        }
      }
      if (score > best) {
        best = score;
        a.object = ref.object;
      }
    }
  }

  [[nodiscard]] labels::LabelConfig config() const {
    labels::LabelConfig c;
    c.mode = labels::BudgetMode::box_share;
    c.share = options.box_share;
    c.seed = options.seed;
    return c;
  }

  [[nodiscard]] labels::LabelSet label_set() const {
    labels::LabelSet set;
    set.dataset = options.data.string();
    set.config = config();
    for (const FrameState& f : frames) {
      labels::FrameLabels out;
      out.frame_id = f.id;
      out.skipped_empty = f.skipped_empty;
      out.dropped_clusters = f.dropped;
      // Without truth a label names no object (null in the file), which check_fits and the
      // trainer accept; unmatched labels of a frame with truth get indices past its objects, so
      // check_fits names them instead of training on them.
      const bool no_truth = f.labellable.empty();
      auto next = static_cast<std::uint32_t>(f.objects.size());
      for (const Annotation& a : f.labels) {
        const std::uint32_t object = a.object ? *a.object : no_truth ? labels::kNoObject : next++;
        if (a.is_box) {
          labels::BoxLabel b;
          b.object = object;
          b.cls = a.cls;
          b.box = a.box;
          b.pseudo_score = a.pseudo_score;
          b.seconds = a.seconds;
          out.boxes.push_back(b);
        } else {
          labels::ClusterLabel c = cluster_cache.at(a.uid);
          c.object = object;
          c.cls = a.cls;
          c.seconds = a.seconds;
          out.clusters.push_back(std::move(c));
        }
      }
      out.num_objects = f.labellable.empty() ? static_cast<std::uint32_t>(f.labels.size())
                                             : static_cast<std::uint32_t>(f.labellable.size());
      set.frames.push_back(std::move(out));
    }
    return set;
  }

  void save() { write_file_atomically(options.out, labels::label_set_to_json(label_set())); }

  // One function per kind, taking references: with one function and a null pointer for the
  // other kind, GCC 12 at -O3 warns (-Warray-bounds) about the branch a call never takes.
  Annotation from_box(const FrameState& f, const labels::BoxLabel& b) {
    Annotation a;
    a.uid = next_uid++;
    a.is_box = true;
    a.cls = b.cls;
    a.box = b.box;
    a.pseudo_score = b.pseudo_score;
    a.seconds = b.seconds;
    if (!f.labellable.empty() && b.object < f.objects.size()) {
      a.object = b.object;
    }
    return a;
  }

  Annotation from_cluster(const FrameState& f, const labels::ClusterLabel& c) {
    Annotation a;
    a.uid = next_uid++;
    a.cls = c.cls;
    a.point_ids = c.point_ids;
    a.seconds = c.seconds;
    if (!f.labellable.empty() && c.object < f.objects.size()) {
      a.object = c.object;
    }
    cluster_cache[a.uid] = c;
    return a;
  }

  void load_labels(const labels::LabelSet& set, const std::filesystem::path& file) {
    if (set.frames.size() != frames.size()) {
      throw std::runtime_error(file.string() + ": holds " + std::to_string(set.frames.size()) +
                               " frames, the data set " + std::to_string(frames.size()));
    }
    for (std::size_t i = 0; i < frames.size(); ++i) {
      FrameState& f = frames[i];
      const labels::FrameLabels& in = set.frames[i];
      if (in.frame_id != f.id) {
        throw std::runtime_error(file.string() + ": frame " + std::to_string(i) + " is '" +
                                 in.frame_id + "', the data set's '" + f.id + "'");
      }
      f.dropped = in.dropped_clusters;
      for (const auto& b : in.boxes) {
        f.labels.push_back(from_box(f, b));
      }
      for (const auto& c : in.clusters) {
        f.labels.push_back(from_cluster(f, c));
      }
    }
  }

  void load_suggestions(const std::filesystem::path& path) {
    if (std::filesystem::is_directory(path)) {
      std::vector<std::string> ids;
      std::vector<std::optional<io::Calib>> calibs;
      for (const FrameState& f : frames) {
        ids.push_back(f.id);
        calibs.push_back(f.calib);
      }
      const eval::ResultFolder results = eval::read_result_folder(path, ids, calibs);
      for (std::size_t i = 0; i < frames.size(); ++i) {
        for (const io::Object& o : results.predictions[i]) {
          if (const auto cls = io::label_class(o.type)) {
            frames[i].suggestions.push_back({true, *cls, o.box, {}, o.score});
          }
        }
      }
      return;
    }
    const labels::LabelSet set = labels::read_label_set(path);
    for (const labels::FrameLabels& in : set.frames) {
      const auto it = index.find(in.frame_id);
      if (it == index.end()) {
        throw std::runtime_error(path.string() + ": frame '" + in.frame_id +
                                 "' is not in the data set");
      }
      FrameState& f = frames[it->second];
      for (const auto& b : in.boxes) {
        f.suggestions.push_back({true, b.cls, b.box, {}, 1.0F});
      }
      for (const auto& c : in.clusters) {
        f.suggestions.push_back({false, c.cls, {}, c.point_ids, 1.0F});
      }
    }
  }

  // Suggestions already taken (accepted before a restart) are not offered again.
  void close_taken_suggestions() {
    for (FrameState& f : frames) {
      for (Suggestion& s : f.suggestions) {
        for (const Annotation& a : f.labels) {
          const bool same = s.is_box ? a.is_box && geometry::iou_bev(a.box, s.box) > 0.99F
                                     : !a.is_box && a.point_ids == s.point_ids;
          if (same) {
            s.state = SuggestionState::accepted;
          }
        }
      }
    }
  }

  void choose_budget() {
    if (has_truth) {
      std::vector<labels::ObjectRef> all;
      for (const FrameState& f : frames) {
        all.insert(all.end(), f.labellable.begin(), f.labellable.end());
      }
      if (all.empty()) {
        return;
      }
      const auto flags = labels::select_box_objects(all, options.box_share, {}, options.seed);
      for (std::size_t k = 0; k < all.size(); ++k) {
        if (flags[k] != 0) {
          frames[all[k].frame].box_objects.push_back(all[k].object);
        }
      }
      return;
    }
    const auto flags = labels::select_frames(frames.size(), options.box_share, options.seed);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      frames[i].box_frame = flags[i] != 0;
    }
  }

  [[nodiscard]] Json frame_json(const FrameState& f) const {
    Json labels_j = Json::array();
    for (const Annotation& a : f.labels) {
      Json j{{"uid", a.uid},
             {"kind", a.is_box ? "box" : "cluster"},
             {"class", std::string(io::name(a.cls))}};
      if (a.is_box) {
        j["box"] = box_json(a.box);
      } else {
        j["points"] = a.point_ids;
      }
      j["seconds"] = a.seconds ? Json(*a.seconds) : Json();
      j["object"] = a.object ? Json(*a.object) : Json();
      j["matched"] = f.labellable.empty() || a.object.has_value();
      j["suggestion"] = a.suggestion ? Json(*a.suggestion) : Json();
      labels_j.push_back(std::move(j));
    }
    Json sugg = Json::array();
    for (std::size_t i = 0; i < f.suggestions.size(); ++i) {
      const Suggestion& s = f.suggestions[i];
      Json j{{"index", i},
             {"kind", s.is_box ? "box" : "cluster"},
             {"class", std::string(io::name(s.cls))},
             {"score", s.score},
             {"state", std::string(state_name(s.state))}};
      if (s.is_box) {
        j["box"] = box_json(s.box);
      } else {
        j["points"] = s.point_ids;
      }
      sugg.push_back(std::move(j));
    }
    Json hints = Json::array();
    for (const std::uint32_t o : f.box_objects) {
      const bool boxed = std::any_of(f.labels.begin(), f.labels.end(), [&](const Annotation& a) {
        return a.is_box && a.object == o;
      });
      const auto& b = f.objects[o].box;
      hints.push_back({{"object", o}, {"x", b.x}, {"y", b.y}, {"boxed", boxed}});
    }
    return Json{{"id", f.id},
                {"index", index.at(f.id)},
                {"revision", f.revision},
                {"has_truth", !f.labellable.empty()},
                {"labels", std::move(labels_j)},
                {"suggestions", std::move(sugg)},
                {"box_objects", std::move(hints)},
                {"box_frame", f.box_frame}};
  }

  Annotation& label(FrameState& f, std::uint64_t uid) {
    for (Annotation& a : f.labels) {
      if (a.uid == uid) {
        return a;
      }
    }
    not_found("frame '" + f.id + "' has no label " + std::to_string(uid));
  }

  // A change is kept only once it is on disk; if saving fails the change is undone.
  template <class Change>
  std::string commit(FrameState& f, Change&& change) {
    const std::vector<Annotation> before_labels = f.labels;
    const std::vector<Suggestion> before_suggestions = f.suggestions;
    Json extra = change();
    try {
      save();
    } catch (...) {
      f.labels = before_labels;
      f.suggestions = before_suggestions;
      throw;
    }
    ++f.revision;
    Json j = frame_json(f);
    for (auto& [k, v] : extra.items()) {
      j[k] = v;
    }
    return j.dump();
  }
};

Session::Session(SessionOptions options) : s_(std::make_unique<State>()) {
  s_->options = std::move(options);
  const auto ids = kitti::list_frames(s_->options.data);
  if (ids.empty()) {
    throw std::runtime_error(s_->options.data.string() + ": no frames in velodyne/");
  }
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const io::Frame frame = kitti::read_frame(s_->options.data, ids[i]);
    FrameState f;
    f.id = ids[i];
    f.objects = frame.objects;
    f.calib = frame.calib;
    f.labellable = labels::labellable_objects(frame, static_cast<std::uint32_t>(i));
    for (const io::Object& o : frame.objects) {
      if (io::label_class(o.type)) {
        ++f.skipped_empty;
      }
    }
    f.skipped_empty -= static_cast<std::uint32_t>(f.labellable.size());
    s_->has_truth = s_->has_truth || !f.labellable.empty();
    s_->index[f.id] = i;
    s_->frames.push_back(std::move(f));
  }
  labels::validate(s_->config());
  if (std::filesystem::exists(s_->options.out)) {
    // Resume. A file that does not read is the user's work: refuse, never overwrite it.
    s_->load_labels(labels::read_label_set(s_->options.out), s_->options.out);
  } else if (s_->options.start_labels) {
    s_->load_labels(labels::read_label_set(*s_->options.start_labels), *s_->options.start_labels);
  }
  if (s_->options.suggest) {
    s_->load_suggestions(*s_->options.suggest);
  }
  s_->close_taken_suggestions();
  s_->choose_budget();
  s_->save();
}

Session::~Session() = default;

const std::filesystem::path& Session::out() const noexcept {
  return s_->options.out;
}

std::string Session::overview_json() const {
  const std::lock_guard lock(mutex_);
  Json frames = Json::array();
  for (const FrameState& f : s_->frames) {
    frames.push_back({{"id", f.id},
                      {"labels", f.labels.size()},
                      {"objects", f.labellable.size()},
                      {"box_objects", f.box_objects.size()},
                      {"box_frame", f.box_frame}});
  }
  return Json{{"data", s_->options.data.string()},           {"out", s_->options.out.string()},
              {"box_share", s_->options.box_share},          {"has_truth", s_->has_truth},
              {"classes", {"Car", "Pedestrian", "Cyclist"}}, {"frames", std::move(frames)}}
      .dump();
}

std::vector<float> Session::points(const std::string& frame_id) const {
  const std::lock_guard lock(mutex_);
  const LoadedFrame& lf = s_->load(frame_id);
  std::vector<float> out;
  out.reserve(lf.frame.points.size() * 5);
  for (std::size_t i = 0; i < lf.frame.points.size(); ++i) {
    const auto& p = lf.frame.points[i];
    out.insert(out.end(), {p.x, p.y, p.z, p.intensity, lf.ground[i] != 0 ? 1.0F : 0.0F});
  }
  return out;
}

std::string Session::frame_json(const std::string& frame_id) const {
  const std::lock_guard lock(mutex_);
  return s_->frame_json(s_->frame(frame_id)).dump();
}

std::vector<std::uint32_t> Session::cluster_points(const std::string& frame_id,
                                                   const labels::ThreeClicks& clicks) const {
  const std::lock_guard lock(mutex_);
  const LoadedFrame& lf = s_->load(frame_id);
  std::vector<std::uint32_t> ids = labels::points_in_parallelogram(lf.frame.points, clicks);
  std::erase_if(ids, [&](std::uint32_t id) { return lf.ground[id] != 0; });
  return ids;
}

std::string Session::add_label(const std::string& frame_id, const std::string& body) {
  const std::lock_guard lock(mutex_);
  FrameState& f = s_->frame(frame_id);
  const Json j = Json::parse(body, nullptr, false);
  if (!j.is_object()) {
    bad_request("a label must be a JSON object");
  }
  Annotation a;
  a.uid = s_->next_uid++;
  a.cls = parse_class(j.value("class", std::string()));
  const std::string kind = j.value("kind", std::string());
  if (j.contains("seconds")) {
    if (!j["seconds"].is_number() || !(j["seconds"].get<double>() >= 0.0)) {
      bad_request("seconds must be a number >= 0");
    }
    a.seconds = j["seconds"].get<float>();
  }
  if (j.contains("suggestion")) {
    if (!j["suggestion"].is_number_unsigned() ||
        j["suggestion"].get<std::size_t>() >= f.suggestions.size()) {
      bad_request("no such suggestion");
    }
    a.suggestion = j["suggestion"].get<std::uint32_t>();
  }
  if (kind == "box") {
    a.is_box = true;
    a.box = parse_box(j.value("box", Json()));
  } else if (kind == "cluster") {
    const LoadedFrame& lf = s_->load(frame_id);
    std::vector<std::uint32_t> ids;
    if (j.contains("clicks")) {
      const Json& c = j["clicks"];
      if (!c.is_array() || c.size() != 3) {
        bad_request("clicks must be three [x, y] pairs");
      }
      std::array<geometry::Vec2, 3> p{};
      for (std::size_t k = 0; k < 3; ++k) {
        if (!c[k].is_array() || c[k].size() != 2 || !c[k][0].is_number() || !c[k][1].is_number()) {
          bad_request("clicks must be three [x, y] pairs");
        }
        p[k] = {c[k][0].get<float>(), c[k][1].get<float>()};
      }
      ids = labels::points_in_parallelogram(lf.frame.points, {p[0], p[1], p[2]});
      std::erase_if(ids, [&](std::uint32_t id) { return lf.ground[id] != 0; });
    } else if (j.contains("points") && j["points"].is_array()) {
      for (const Json& v : j["points"]) {
        if (!v.is_number_unsigned()) {
          bad_request("points must be point indices");
        }
        ids.push_back(v.get<std::uint32_t>());
      }
    } else {
      bad_request("a cluster needs clicks or points");
    }
    if (ids.empty()) {
      bad_request("the cluster holds no point (ground removed)");
    }
    try {
      s_->cluster_cache[a.uid] = labels::make_cluster(lf.frame.points, std::move(ids), a.cls, 0);
    } catch (const std::exception& e) {
      bad_request(e.what());
    }
    a.point_ids = s_->cluster_cache[a.uid].point_ids;
  } else {
    bad_request("kind must be box or cluster, got '" + kind + "'");
  }
  s_->match(f, a);
  return s_->commit(f, [&] {
    if (a.suggestion) {
      f.suggestions[*a.suggestion].state = SuggestionState::accepted;
    }
    f.labels.push_back(a);
    return Json{{"uid", a.uid}};
  });
}

std::string Session::update_label(const std::string& frame_id, std::uint64_t uid,
                                  const std::string& body) {
  const std::lock_guard lock(mutex_);
  FrameState& f = s_->frame(frame_id);
  Annotation a = s_->label(f, uid);
  const Json j = Json::parse(body, nullptr, false);
  if (!j.is_object()) {
    bad_request("an update must be a JSON object");
  }
  if (j.contains("class")) {
    a.cls = parse_class(j["class"].is_string() ? j["class"].get<std::string>() : "");
  }
  if (j.contains("box")) {
    if (!a.is_box) {
      bad_request("a cluster has no box");
    }
    a.box = parse_box(j["box"]);
  }
  if (j.contains("seconds")) {
    if (!j["seconds"].is_number() || !(j["seconds"].get<double>() >= 0.0)) {
      bad_request("seconds must be a number >= 0");
    }
    a.seconds = j["seconds"].get<float>();
  }
  s_->match(f, a);
  return s_->commit(f, [&] {
    s_->label(f, uid) = a;
    return Json::object();
  });
}

std::string Session::delete_label(const std::string& frame_id, std::uint64_t uid) {
  const std::lock_guard lock(mutex_);
  FrameState& f = s_->frame(frame_id);
  const Annotation a = s_->label(f, uid);
  return s_->commit(f, [&] {
    if (a.suggestion) {
      f.suggestions[*a.suggestion].state = SuggestionState::open;
    }
    std::erase_if(f.labels, [&](const Annotation& x) { return x.uid == uid; });
    return Json::object();
  });
}

std::string Session::set_suggestion(const std::string& frame_id, std::uint32_t index,
                                    const std::string& state) {
  const std::lock_guard lock(mutex_);
  FrameState& f = s_->frame(frame_id);
  if (index >= f.suggestions.size()) {
    not_found("frame '" + frame_id + "' has no suggestion " + std::to_string(index));
  }
  SuggestionState next = SuggestionState::open;
  if (state == "rejected") {
    next = SuggestionState::rejected;
  } else if (state != "open") {
    bad_request("a suggestion's state is open or rejected (accept by adding its label)");
  }
  return s_->commit(f, [&] {
    f.suggestions[index].state = next;
    return Json::object();
  });
}

labels::LabelSet Session::label_set() const {
  const std::lock_guard lock(mutex_);
  return s_->label_set();
}

SessionSummary Session::summary() const {
  const std::lock_guard lock(mutex_);
  SessionSummary r;
  for (const FrameState& f : s_->frames) {
    for (const Annotation& a : f.labels) {
      (a.is_box ? r.boxes : r.clusters) += 1;
      r.unmatched += !f.labellable.empty() && !a.object ? 1 : 0;
    }
  }
  return r;
}

}  // namespace mixsup::annotate
