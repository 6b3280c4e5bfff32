#include "mixsup/eval/devkit_files.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <system_error>

namespace mixsup::eval::devkit {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> txt_stems(const fs::path& dir) {
  std::vector<std::string> stems;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".txt") {
      stems.push_back(e.path().stem().string());
    }
  }
  std::sort(stems.begin(), stems.end());
  return stems;
}

}  // namespace

LoadedFrames load_frames(const fs::path& data, const fs::path& results, std::size_t limit) {
  std::error_code ec;
  const fs::path labels = data / "label_2";
  if (!fs::is_directory(labels, ec)) {
    throw std::runtime_error(labels.string() +
                             ": no label_2 folder (ground truth) in the data set");
  }
  if (!fs::is_directory(results, ec)) {
    throw std::runtime_error(results.string() + ": not a folder of result files");
  }
  LoadedFrames out;
  out.results_dir = results;
  const bool has_data = fs::is_directory(results / "data", ec);
  const std::vector<std::string> top = txt_stems(results);
  if (has_data) {
    if (!top.empty()) {
      throw std::runtime_error(results.string() + ": holds both result files (" + top.front() +
                               ".txt, ...) and a data/ folder; give one of them as --results");
    }
    out.results_dir = results / "data";
    out.devkit_layout = true;
  }
  std::vector<std::string> ids = txt_stems(labels);
  if (limit > 0 && ids.size() > limit) {
    ids.resize(limit);
  }
  const std::set<std::string> id_set(ids.begin(), ids.end());
  for (const std::string& stem : txt_stems(out.results_dir)) {
    if (id_set.count(stem) == 0) {
      out.unmatched_files.push_back(stem);
    }
  }
  for (const std::string& id : ids) {
    FrameRows f;
    f.id = id;
    f.ground_truth = parse_ground_truth(read_text(labels / (id + ".txt")));
    const fs::path det = out.results_dir / (id + ".txt");
    if (fs::exists(det, ec)) {
      f.detections = parse_detections(read_text(det));
    } else {
      ++out.missing_files;
    }
    out.frames.push_back(std::move(f));
  }
  return out;
}

}  // namespace mixsup::eval::devkit
