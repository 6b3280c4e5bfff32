#pragma once
// The training split in memory: one Sample per labelled frame (points + box and cluster labels
// of the label set) and the copy-paste database built from the box labels only.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <span>
#include <vector>

#include "mixsup/labels/label_set.hpp"
#include "mixsup/train/assign/gt_database.hpp"
#include "mixsup/train/assign/sample.hpp"

namespace mixsup::train {

struct TrainingData {
  std::vector<Sample> samples;  // label-set order
  GtDatabase database;
  std::size_t box_labels = 0;
  std::size_t cluster_labels = 0;
  // Frames of the label set left out: objects but not one label (never annotated).
  std::size_t unannotated_frames = 0;
};

// Called after each chunk of frames with (frames loaded, total).
using LoadProgress = std::function<void(std::size_t, std::size_t)>;

// Reads every frame the label set names from the KITTI-layout folder `dataset` (2 threads, in
// chunks so at most a chunk of full frames is in memory at once) and builds the samples and the
// database. Frames the label set never annotated (objects, not one label: frame_share's
// unchosen frames) are left out and counted. Throws what the readers throw (file and line), and
// TrainError when the label set does not fit the frames.
[[nodiscard]] TrainingData load_training_data(const std::filesystem::path& dataset,
                                              const labels::LabelSet& set,
                                              const LoadProgress& progress = {}, int threads = 2);

// The same from frames already in memory (tests, small experiments).
[[nodiscard]] TrainingData make_training_data(std::span<const io::Frame> frames,
                                              const labels::LabelSet& set);

}  // namespace mixsup::train
