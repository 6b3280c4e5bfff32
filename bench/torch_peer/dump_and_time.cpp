// torch_peer_io: mixsup's side of the PyTorch peer (bench/torch_peer/README.md). Loads a frozen
// detector, pillarises synthetic frames, runs the network once per frame and dumps its inputs
// (exactly what the graph consumes) and its two raw outputs, so torch_peer.py can feed the same
// tensors to its PyTorch copy and compare; with --time-runs it also times the network alone on
// the calling thread. Pre- and post-processing stay out of the comparison: the peer would have
// to reimplement them in Python, which measures Python, not the network.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "mixsup/detectors/architecture.hpp"
#include "mixsup/detectors/inference.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/nn/op.hpp"
#include "mixsup/sim/scene.hpp"
#include "mixsup/sim/sensor.hpp"

namespace {

namespace det = mixsup::detectors;
namespace nn = mixsup::nn;
namespace fs = std::filesystem;
using nlohmann::json;

struct Args {
  std::string weights;
  std::string out;
  int frames = 1;
  std::uint64_t seed = 3;
  int time_runs = 0;
  bool breakdown = false;
};

// Raw little-endian values plus the manifest entry that describes them.
static_assert(std::endian::native == std::endian::little, "the dump format is little-endian");
template <typename T>
json write_raw(const fs::path& dir, const std::string& name, std::span<const T> values,
               std::vector<std::int64_t> shape, const char* dtype) {
  std::size_t count = 1;
  for (const std::int64_t d : shape) {
    count *= static_cast<std::size_t>(d);
  }
  if (count != values.size()) {
    throw std::runtime_error(name + ": " + std::to_string(values.size()) +
                             " values for a shape of " + std::to_string(count));
  }
  const std::string file = name + ".bin";
  std::ofstream os(dir / file, std::ios::binary);
  os.write(reinterpret_cast<const char*>(values.data()),
           static_cast<std::streamsize>(values.size_bytes()));
  if (!os) {
    throw std::runtime_error("cannot write " + (dir / file).string());
  }
  return {{"file", file}, {"dtype", dtype}, {"shape", shape}};
}

json write_tensor(const fs::path& dir, const std::string& name, nn::ConstTensor t) {
  return write_raw<float>(dir, name, t.span(), {t.n(), t.h(), t.w(), t.c()}, "float32");
}

double elapsed_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The stage a graph node belongs to, named as torch_peer.py names its stages.
std::string stage_of(const std::string& node) {
  if (node == "pfn") {
    return "pfn (linear)";
  }
  if (node == "pfn.max") {
    return "pillar max";
  }
  if (node == "scatter") {
    return "scatter to BEV";
  }
  if (node == "neck") {
    return "concat";
  }
  if (node.rfind("block", 0) == 0) {
    return node.substr(0, node.find('.'));
  }
  if (node == std::string(det::kHeatmapOutput) || node == std::string(det::kRegressionOutput)) {
    return "head.heatmap + head.regression";
  }
  return node;
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Median ms per stage: the graph's nodes run one by one with the kernel calls of
// nn::FrozenGraph::run (models/nn/src/frozen_graph.cpp), each with its own output buffer, timed
// per node. The heatmap it produces must equal Inference's, or the breakdown is of something
// else. Per-node buffers instead of the planned arena and the clock reads between nodes make
// the stages' sum differ a little from the network's own time.
json stage_breakdown(const mixsup::model::FrozenDetector& model, const det::PillarStats& stats,
                     const det::InferenceBuffers& buffers, nn::ConstTensor reference, int runs) {
  const nn::Graph& g = model.graph;
  const std::vector<nn::Node>& nodes = g.nodes();
  const nn::Shape input_shape = nn::Shape::matrix(stats.points_kept, det::kPointFeatures);
  std::vector<nn::LayerPlan> plans(nodes.size());
  int failed = -1;
  if (g.plan(std::span<const nn::Shape>(&input_shape, 1), stats.pillars, 1, plans, &failed) !=
      nn::Status::ok) {
    throw std::runtime_error("breakdown: planning failed at node " + std::to_string(failed));
  }
  std::vector<nn::AlignedBuffer> outputs;
  std::size_t scratch_floats = 0;
  for (const nn::LayerPlan& p : plans) {
    outputs.emplace_back(p.output.size());
    scratch_floats = std::max(scratch_floats, p.scratch_floats);
  }
  nn::AlignedBuffer scratch(scratch_floats);
  std::vector<std::span<const float>> weight(nodes.size());
  std::vector<std::span<const float>> bias(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (!nodes[i].has_weights()) {
      continue;
    }
    const mixsup::weights::TensorInfo* w = model.file.find(nodes[i].name + ".weight");
    const mixsup::weights::TensorInfo* b =
        nodes[i].frozen_bias() ? model.file.find(nodes[i].name + ".bias") : nullptr;
    if (w == nullptr || (nodes[i].frozen_bias() && b == nullptr)) {
      throw std::runtime_error("breakdown: missing tensor of node " + nodes[i].name);
    }
    weight[i] = w->floats();
    bias[i] = b == nullptr ? std::span<const float>{} : b->floats();
  }
  const auto rows = static_cast<std::size_t>(stats.points_kept);
  nn::ConstTensor features;
  if (nn::make_view(
          std::span<const float>(buffers.pillars.features.data(), rows * det::kPointFeatures),
          input_shape, features) != nn::Status::ok) {
    throw std::runtime_error("breakdown: bad feature view");
  }
  const std::span<const std::int32_t> pillar_of_point(buffers.pillars.pillar_of_point.data(), rows);
  const std::span<const nn::BevCoord> coords(buffers.pillars.coords.data(),
                                             static_cast<std::size_t>(stats.pillars));

  std::vector<nn::ConstTensor> views(nodes.size());
  std::vector<std::string> stage_names;
  std::vector<std::vector<double>> stage_ms;
  std::vector<std::size_t> stage_index(nodes.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const std::string s = stage_of(nodes[i].name);
    const auto it = std::find(stage_names.begin(), stage_names.end(), s);
    stage_index[i] = static_cast<std::size_t>(it - stage_names.begin());
    if (it == stage_names.end()) {
      stage_names.push_back(s);
    }
  }
  stage_ms.resize(stage_names.size());
  std::vector<double> totals;
  for (int r = 0; r < 3 + runs; ++r) {
    std::vector<double> this_run(stage_names.size(), 0.0);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const nn::Node& n = nodes[i];
      if (n.op == nn::OpKind::input) {
        views[i] = features;
        continue;
      }
      nn::Tensor out;
      if (nn::make_view(outputs[i].span(), plans[i].output, out) != nn::Status::ok) {
        throw std::runtime_error("breakdown: bad output view of " + n.name);
      }
      std::vector<nn::ConstTensor> parts;
      for (const int k : n.inputs) {
        parts.push_back(views[static_cast<std::size_t>(k)]);
      }
      const nn::GraphInputs graph_inputs{{}, pillar_of_point, coords, stats.pillars, 1};
      const nn::OpForward args{n,
                               parts,
                               nn::ConvWeights{weight[i], bias[i]},
                               n.options.activation,
                               graph_inputs,
                               out,
                               scratch.span(),
                               {}};
      const auto t0 = std::chrono::steady_clock::now();
      // The runtime's own per-op forward, so the breakdown times what FrozenGraph runs.
      const nn::Status status = nn::op_def(n.op).forward(args);
      this_run[stage_index[i]] += elapsed_ms(t0);
      if (status != nn::Status::ok) {
        throw std::runtime_error("breakdown: node " + n.name + ": " +
                                 std::string(nn::describe(status)));
      }
      views[i] = out;
    }
    if (r >= 3) {
      double total = 0.0;
      for (std::size_t s = 0; s < this_run.size(); ++s) {
        stage_ms[s].push_back(this_run[s]);
        total += this_run[s];
      }
      totals.push_back(total);
    }
  }
  const nn::ConstTensor heat = views[static_cast<std::size_t>(g.find(det::kHeatmapOutput))];
  if (heat.size() != reference.size() ||
      !std::equal(heat.span().begin(), heat.span().end(), reference.span().begin())) {
    throw std::runtime_error("breakdown: per-node heatmap differs from Inference's");
  }
  json stages = json::array();
  for (std::size_t s = 0; s < stage_names.size(); ++s) {
    if (stage_names[s] != std::string(det::kPointsInput)) {
      stages.push_back({{"stage", stage_names[s]}, {"median_ms", median_of(stage_ms[s])}});
    }
  }
  return {{"runs", runs}, {"total_median_ms", median_of(totals)}, {"stages", stages}};
}

int run(const Args& a) {
  mixsup::model::FrozenDetector model;
  if (const mixsup::weights::Error e = mixsup::model::load_frozen_detector(a.weights, model);
      !e.ok()) {
    throw std::runtime_error(e.message());
  }
  det::Inference inference(model.config, model.graph);
  std::string problem;
  if (inference.bind(
          [&](std::string_view name) {
            const mixsup::weights::TensorInfo* t = model.file.find(name);
            return t == nullptr ? std::span<const float>{} : t->floats();
          },
          &problem) != nn::Status::ok) {
    throw std::runtime_error(a.weights + ": " + problem);
  }
  det::InferenceStorage storage(inference);
  const det::InferenceBuffers buffers = storage.buffers();

  // Frame k of the dump uses seed + k; the timing runs on the last one.
  fs::create_directories(a.out);
  json manifest;
  manifest["weights"] = fs::absolute(a.weights).string();
  manifest["config"] = {{"grid_h", model.config.grid.height()},
                        {"grid_w", model.config.grid.width()},
                        {"point_features", det::kPointFeatures}};
  manifest["frames"] = json::array();
  det::PillarStats stats;
  for (int k = 0; k < a.frames; ++k) {
    const std::uint64_t seed = a.seed + static_cast<std::uint64_t>(k);
    const mixsup::io::Frame frame = mixsup::sim::simulate_frame(
        mixsup::sim::preset("default"), {}, seed, "seed" + std::to_string(seed));
    stats = inference.preprocess(frame.points, buffers);
    if (const nn::Status s = inference.network(stats, buffers); s != nn::Status::ok) {
      throw std::runtime_error("network failed at node " + std::to_string(inference.failed_node()) +
                               ": " + std::string(nn::describe(s)));
    }
    const fs::path dir = fs::path(a.out) / ("frame" + std::to_string(k));
    fs::create_directories(dir);
    const auto rows = static_cast<std::size_t>(stats.points_kept);
    const auto pillars = static_cast<std::size_t>(stats.pillars);
    // BevCoord is three int32 (batch, y, x), written as a {pillars, 3} int32 array.
    static_assert(sizeof(nn::BevCoord) == 3 * sizeof(std::int32_t));
    std::vector<std::int32_t> coords(pillars * 3);
    for (std::size_t p = 0; p < pillars; ++p) {
      coords[p * 3 + 0] = buffers.pillars.coords[p].batch;
      coords[p * 3 + 1] = buffers.pillars.coords[p].y;
      coords[p * 3 + 2] = buffers.pillars.coords[p].x;
    }
    json f;
    f["seed"] = seed;
    f["dir"] = dir.filename().string();
    f["points_in"] = stats.points_in;
    f["points_kept"] = stats.points_kept;
    f["pillars"] = stats.pillars;
    f["inputs"]["points"] = write_raw<float>(
        dir, "points",
        std::span<const float>(buffers.pillars.features.data(), rows * det::kPointFeatures),
        {stats.points_kept, det::kPointFeatures}, "float32");
    f["inputs"]["pillar_of_point"] = write_raw<std::int32_t>(
        dir, "pillar_of_point",
        std::span<const std::int32_t>(buffers.pillars.pillar_of_point.data(), rows),
        {stats.points_kept}, "int32");
    f["inputs"]["coords"] =
        write_raw<std::int32_t>(dir, "coords", coords, {stats.pillars, 3}, "int32");
    f["outputs"]["heatmap"] = write_tensor(dir, "heatmap", inference.heatmap());
    f["outputs"]["regression"] = write_tensor(dir, "regression", inference.regression());
    manifest["frames"].push_back(f);
  }
  {
    std::ofstream os(fs::path(a.out) / "manifest.json");
    os << manifest.dump(2) << '\n';
    if (!os) {
      throw std::runtime_error("cannot write " + (fs::path(a.out) / "manifest.json").string());
    }
  }
  std::printf("torch_peer_io: wrote %d frame(s) to %s (last: %d points kept, %d pillars)\n",
              a.frames, a.out.c_str(), stats.points_kept, stats.pillars);

  if (a.time_runs > 0) {
    for (int i = 0; i < 3; ++i) {
      (void)inference.network(stats, buffers);
    }
    std::vector<double> ms;
    ms.reserve(static_cast<std::size_t>(a.time_runs));
    for (int i = 0; i < a.time_runs; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const nn::Status s = inference.network(stats, buffers);
      ms.push_back(elapsed_ms(t0));
      if (s != nn::Status::ok) {
        throw std::runtime_error("network failed while timing: " + std::string(nn::describe(s)));
      }
    }
    std::printf("mixsup_network_ms median=%.4f min=%.4f runs=%d\n", median_of(ms),
                *std::min_element(ms.begin(), ms.end()), a.time_runs);
    if (a.breakdown) {
      const json b = stage_breakdown(model, stats, buffers, inference.heatmap(), a.time_runs);
      std::printf("mixsup_breakdown_json %s\n", b.dump().c_str());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mixsup side of the PyTorch peer: dump network inputs/outputs, time the network"};
  Args a;
  app.add_option("--weights", a.weights, "frozen weights file (.mixsupw)")->required();
  app.add_option("--out", a.out, "directory for manifest.json and the raw tensors")->required();
  app.add_option("--frames", a.frames, "synthetic frames to dump (seeds seed, seed+1, ...)")
      ->check(CLI::Range(1, 100));
  app.add_option("--seed", a.seed, "seed of the first synthetic frame");
  app.add_option("--time-runs", a.time_runs,
                 "time the network R times (after 3 warm-ups) on the last frame; 0: no timing")
      ->check(CLI::Range(0, 100000));
  app.add_flag("--breakdown", a.breakdown,
               "with --time-runs: also time each stage (node by node, same kernels) and print "
               "one mixsup_breakdown_json line");
  CLI11_PARSE(app, argc, argv);
  try {
    return run(a);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "torch_peer_io: %s\n", e.what());
    return 1;
  }
}
