// mixsup detect: frozen weights + a data set -> KITTI result files (label_2 columns plus the
// score), the format `mixsup eval` and KITTI's own evaluator read. Frames run one at a time
// through detectors::Inference, the same code the in-vehicle runtime calls.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/detectors/inference.hpp"
#include "mixsup/kitti/dataset.hpp"
#include "mixsup/model/detector_file.hpp"

#include "commands.hpp"
#include "progress.hpp"
#include "result_file.hpp"

namespace mixsup::cli {
namespace {

struct DetectArgs {
  std::string weights;
  std::string data;
  std::string out;
  std::vector<std::string> frames;
  float score_threshold = 0.0F;
};

void run_detect(const DetectArgs& a) {
  model::FrozenDetector model;
  if (const weights::Error e = model::load_frozen_detector(a.weights, model); !e.ok()) {
    throw std::runtime_error(e.message());
  }
  detectors::Config config = model.config;
  if (a.score_threshold > 0.0F) {
    config.decode.score_threshold = a.score_threshold;
  }
  detectors::Inference inference(config, model.graph);
  std::string problem;
  if (inference.bind(
          [&](std::string_view name) {
            const weights::TensorInfo* t = model.file.find(name);
            return t == nullptr ? std::span<const float>{} : t->floats();
          },
          &problem) != nn::Status::ok) {
    throw std::runtime_error(a.weights + ": " + problem);
  }
  detectors::InferenceStorage storage(inference);
  const detectors::InferenceBuffers buffers = storage.buffers();

  const std::vector<std::string> ids = a.frames.empty() ? kitti::list_frames(a.data) : a.frames;
  std::filesystem::create_directories(a.out);
  Progress progress("detect", ids.size());
  std::size_t total = 0;
  double seconds = 0.0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    io::Frame frame = kitti::read_frame(a.data, ids[i]);
    const auto t0 = std::chrono::steady_clock::now();
    const detectors::InferenceResult r = inference.run(frame.points, buffers);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (r.status != nn::Status::ok) {
      throw std::runtime_error("frame " + ids[i] +
                               ": inference failed: " + std::string(nn::describe(r.status)));
    }
    write_result_file(std::filesystem::path(a.out) / (ids[i] + ".txt"), frame, r.detections);
    total += frame.objects.size();
    progress.update(i + 1);
  }
  progress.finish();
  std::printf("wrote %zu result files to %s: %zu detections, %.1f ms per frame (one thread)\n",
              ids.size(), a.out.c_str(), total,
              ids.empty() ? 0.0 : 1e3 * seconds / static_cast<double>(ids.size()));
}

}  // namespace

void add_detect(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "detect", "Run frozen weights on a data set and write KITTI result files with scores");
  auto a = std::make_shared<DetectArgs>();
  cmd->add_option("--weights", a->weights, "Frozen weights (mixsup train / export)")->required();
  cmd->add_option("--data", a->data, "Data set folder (KITTI layout)")->required();
  cmd->add_option("--out", a->out, "Folder for the result files (one NNNNNN.txt per frame)")
      ->required();
  cmd->add_option("--frames", a->frames, "Only these frame ids (default: all)");
  cmd->add_option("--score-threshold", a->score_threshold,
                  "Override the model's decode score threshold");
  cmd->callback([a] { run_detect(*a); });
}

}  // namespace mixsup::cli
