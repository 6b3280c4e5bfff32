#pragma once
// What one annotation session holds: the data set's frames, the labels drawn so far (saved to
// the label-set file of `mixsup labels` after every change), the suggestions to accept or
// reject, and which objects or frames the box budget asks to box. Thread-safe: the server calls
// it from several connections at once (two tabs).

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mixsup/labels/label_set.hpp"
#include "mixsup/labels/three_click.hpp"

namespace mixsup::annotate {

struct SessionOptions {
  std::filesystem::path data;  // KITTI-layout data set (velodyne/ required)
  std::filesystem::path out;   // the label-set file; resumed from when it exists
  std::optional<std::filesystem::path> start_labels;  // starting labels when out does not exist
  // A label-set file (clusters and boxes, e.g. `mixsup autolabel`) or a folder of KITTI result
  // files (a detector's boxes, as `mixsup eval` reads them).
  std::optional<std::filesystem::path> suggest;
  double box_share = 0.1;  // budget hints, chosen as `mixsup labels --share` chooses
  std::uint64_t seed = 0;
};

// The label-set file's shape of a session's labels, with the per-label seconds.
struct SessionSummary {
  std::size_t boxes = 0;
  std::size_t clusters = 0;
  std::size_t unmatched = 0;  // labels of a frame with ground truth that match no true object
};

class Session {
 public:
  // Reads every frame once (ground truth for the object indices and the budget), the labels to
  // resume from and the suggestions. Throws labels::LabelError / std::runtime_error with a
  // message naming the file; a corrupt out file is refused, never overwritten.
  explicit Session(SessionOptions options);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // The JSON of GET /api/session: frames, classes, budget, the out file.
  [[nodiscard]] std::string overview_json() const;
  // Per point x, y, z, intensity, ground (0 or 1) as float32: GET /api/frame/ID/points.
  [[nodiscard]] std::vector<float> points(const std::string& frame_id) const;
  // Labels, suggestions and budget hints of a frame: GET /api/frame/ID.
  [[nodiscard]] std::string frame_json(const std::string& frame_id) const;

  // The cluster of three clicks: the points in the parallelogram (labels/three_click.hpp),
  // ground removed. POST /api/frame/ID/cluster.
  [[nodiscard]] std::vector<std::uint32_t> cluster_points(const std::string& frame_id,
                                                          const labels::ThreeClicks& clicks) const;

  // Label edits, each saved at once; each returns the frame's JSON after the change. body is the
  // wire form of offline/annotate/README.md ("HTTP interface"). Throw AnnotateError.
  std::string add_label(const std::string& frame_id, const std::string& body);
  std::string update_label(const std::string& frame_id, std::uint64_t uid, const std::string& body);
  std::string delete_label(const std::string& frame_id, std::uint64_t uid);
  std::string set_suggestion(const std::string& frame_id, std::uint32_t index,
                             const std::string& state);

  [[nodiscard]] labels::LabelSet label_set() const;
  [[nodiscard]] SessionSummary summary() const;
  [[nodiscard]] const std::filesystem::path& out() const noexcept;

 private:
  struct State;
  std::unique_ptr<State> s_;
  mutable std::mutex mutex_;
};

}  // namespace mixsup::annotate
