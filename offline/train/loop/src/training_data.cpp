#include "mixsup/train/loop/training_data.hpp"

#include <algorithm>
#include <exception>
#include <iterator>
#include <thread>
#include <vector>

#include "mixsup/kitti/dataset.hpp"
#include "mixsup/train/error.hpp"

#include "parallel.hpp"

namespace mixsup::train {
namespace {

constexpr std::size_t kChunk = 64;  // frames in memory at once (~120k points each)

// The database entries of frames [begin, begin + frames.size()) of set.
void add_to_database(std::span<const io::Frame> frames, const labels::LabelSet& set,
                     std::size_t begin, GtDatabase& database) {
  labels::LabelSet chunk;
  chunk.dataset = set.dataset;
  chunk.config = set.config;
  chunk.frames.assign(set.frames.begin() + static_cast<std::ptrdiff_t>(begin),
                      set.frames.begin() + static_cast<std::ptrdiff_t>(begin + frames.size()));
  const GtDatabase part = GtDatabase::build(frames, chunk);
  for (int c = 0; c < io::kNumObjectClasses; ++c) {
    for (const DatabaseEntry& e : part.entries(static_cast<io::ObjectClass>(c))) {
      DatabaseEntry copy = e;
      copy.frame_index += static_cast<std::uint32_t>(begin);
      database.add(std::move(copy));
    }
  }
}

// A frame with labellable objects but not one label was never annotated (frame_share leaves
// 90 % of the frames so): training on it would teach "background" where objects are. Frames
// without objects, and frames whose every cluster came out empty, still count as annotated.
bool annotated(const labels::FrameLabels& f) {
  return f.num_objects == 0 || !f.boxes.empty() || !f.clusters.empty() ||
         !f.dropped_clusters.empty();
}

bool all_annotated(const labels::LabelSet& set) {
  return std::all_of(set.frames.begin(), set.frames.end(), annotated);
}

labels::LabelSet annotated_only(const labels::LabelSet& set) {
  labels::LabelSet out;
  out.dataset = set.dataset;
  out.config = set.config;
  std::copy_if(set.frames.begin(), set.frames.end(), std::back_inserter(out.frames), annotated);
  return out;
}

void count_labels(TrainingData& data) {
  for (const Sample& s : data.samples) {
    data.box_labels += s.boxes.size();
    data.cluster_labels += s.clusters.size();
  }
}

}  // namespace

TrainingData make_training_data(std::span<const io::Frame> frames, const labels::LabelSet& set) {
  labels::check_fits(frames, set);
  if (!all_annotated(set)) {
    std::vector<io::Frame> kept;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (annotated(set.frames[i])) {
        kept.push_back(frames[i]);
      }
    }
    TrainingData data = make_training_data(kept, annotated_only(set));
    data.unannotated_frames = frames.size() - kept.size();
    return data;
  }
  TrainingData data;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    data.samples.push_back(make_sample(frames[i], set.frames[i]));
  }
  add_to_database(frames, set, 0, data.database);
  count_labels(data);
  return data;
}

TrainingData load_training_data(const std::filesystem::path& dataset, const labels::LabelSet& set,
                                const LoadProgress& progress, int threads) {
  if (!all_annotated(set)) {
    TrainingData data = load_training_data(dataset, annotated_only(set), progress, threads);
    data.unannotated_frames = set.frames.size() - data.samples.size();
    return data;
  }
  TrainingData data;
  const std::size_t n = set.frames.size();
  data.samples.resize(n);
  threads = std::max(1, threads);
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    const std::size_t end = std::min(n, begin + kChunk);
    std::vector<io::Frame> frames(end - begin);
    detail::for_each_strided(end - begin, threads, [&](std::size_t k, std::size_t) {
      frames[k] = kitti::read_frame(dataset, set.frames[begin + k].frame_id);
      data.samples[begin + k] = make_sample(frames[k], set.frames[begin + k]);
    });
    add_to_database(frames, set, begin, data.database);
    if (progress) {
      progress(end, n);
    }
  }
  count_labels(data);
  return data;
}

}  // namespace mixsup::train
