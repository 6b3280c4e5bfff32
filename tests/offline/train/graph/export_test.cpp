// Export: the trainer's eval-form forward (batch norm with running statistics as a separate
// step) equals FrozenGraph on the exported and reloaded weights file (batch norm folded into
// the layers, activations fused) on a detector-shaped graph.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/frozen_graph.hpp"
#include "mixsup/train/graph_export.hpp"
#include "mixsup/train/graph_trainer.hpp"
#include "mixsup/weights/reader.hpp"

#include "../nn/grad_check.hpp"

namespace mixsup::train {
namespace {

using nn::AlignedBuffer;
using nn::Shape;

nn::Graph detector_like() {
  nn::Graph g;
  const int pts = g.input("points", 5);
  const int pfn = g.linear("pfn", pts, 8);
  const int pm = g.pillar_max("pillar_max", pfn);
  const int bev = g.scatter_to_bev("scatter", pm, 12, 12);
  const int b1 = g.conv2d("block1", bev, 8, 3, 1);
  const int b2 = g.conv2d("block2", b1, 16, 3, 2);
  const int up = g.conv_transpose2d("up2", b2, 8, 2);
  const int cat = g.concat("concat", {b1, up});
  nn::LayerOptions biased;  // bias and batch norm: the fold keeps both
  biased.bias = true;
  const int shared = g.conv2d("shared", cat, 8, 3, 1, biased);
  nn::LayerOptions head;
  head.bias = true;
  head.batch_norm = false;
  head.activation = nn::Activation::none;
  const int logits = g.conv2d("head.heatmap", shared, 2, 1, 1, head);
  g.mark_output(logits);
  g.mark_output(g.sigmoid("head.heatmap.prob", logits));
  return g;
}

TEST(GraphExport, FrozenForwardEqualsTheEvalForward) {
  GraphTrainerConfig c;
  c.replicas = 1;
  c.threads = 1;
  c.seed = 17;
  GraphTrainer t(detector_like(), c);
  // Running statistics and affine parameters far from their initial values, so folding matters.
  std::uint64_t seed = 100;
  for (const GraphParam& p : t.params()) {
    const std::string& n = p.name;
    const auto fill = [&](double lo, double hi) {
      const AlignedBuffer v = test::random_buffer(p.value.size(), seed++, lo, hi);
      std::copy_n(v.data(), v.size(), t.param(n).value.begin());
    };
    if (n.ends_with(".bn.var")) {
      fill(0.2, 3.0);
    } else if (n.ends_with(".bn.mean") || n.ends_with(".bn.beta") || n.ends_with(".bias")) {
      fill(-0.5, 0.5);
    } else if (n.ends_with(".bn.gamma")) {
      fill(0.5, 1.5);
    }
  }
  const std::ptrdiff_t points = 90;
  const std::ptrdiff_t pillars = 30;
  const AlignedBuffer features = test::random_buffer(static_cast<std::size_t>(points * 5), 3);
  const nn::ConstTensor ft = test::cview(features, Shape::matrix(points, 5));
  std::vector<std::int32_t> pillar_of_point;
  for (std::ptrdiff_t i = 0; i < points; ++i) {
    pillar_of_point.push_back(static_cast<std::int32_t>((i * 7) % pillars));
  }
  std::vector<nn::BevCoord> coords;
  for (std::ptrdiff_t p = 0; p < pillars; ++p) {
    const std::ptrdiff_t cell = (p * 29) % 144;
    coords.push_back({static_cast<std::int32_t>(p % 2), static_cast<std::int32_t>(cell / 12),
                      static_cast<std::int32_t>(cell % 12)});
  }
  const nn::GraphInputs in{{&ft, 1}, pillar_of_point, coords, pillars, 2};
  const std::vector<nn::ConstTensor> eval = [&] {
    const std::span<const nn::ConstTensor> o = t.forward_eval(in);
    return std::vector<nn::ConstTensor>(o.begin(), o.end());
  }();

  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("mixsup_export_" + std::to_string(::getpid()) + ".weights");
  export_frozen(t, path, "test-detector", R"({"canvas": 12})");
  std::vector<weights::TensorSpec> expected;
  for (const nn::ParamSpec& s : t.graph().frozen_params()) {
    expected.push_back({s.name, s.shape});
  }
  weights::WeightsFile file;
  const weights::Error e = weights::load_weights(path, {"test-detector", expected}, file);
  ASSERT_TRUE(e.ok()) << e.message();
  EXPECT_EQ(file.config_json(), R"({"canvas": 12})");
  EXPECT_EQ(file.find("pfn.bn.gamma"), nullptr);  // folded away

  nn::FrozenGraph net(t.graph(), {points, pillars, 2, {}});
  std::string problem;
  ASSERT_EQ(net.bind(
                [&](std::string_view name) -> std::span<const float> {
                  const weights::TensorInfo* info = file.find(name);
                  return info == nullptr ? std::span<const float>{} : info->floats();
                },
                &problem),
            nn::Status::ok)
      << problem;
  AlignedBuffer ws(net.plan().total_floats());
  ASSERT_EQ(net.run(in, ws.span()), nn::Status::ok);
  ASSERT_EQ(net.outputs().size(), eval.size());
  for (std::size_t k = 0; k < eval.size(); ++k) {
    const nn::ConstTensor a = eval[k];
    const nn::ConstTensor b = net.outputs()[k];
    ASSERT_EQ(a.shape(), b.shape());
    double max_diff = 0.0;
    double max_abs = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      max_diff = std::max(max_diff, std::abs(static_cast<double>(a.data()[i]) - b.data()[i]));
      max_abs = std::max(max_abs, std::abs(static_cast<double>(a.data()[i])));
    }
    std::printf("  output %zu: max |eval - frozen| = %.3e (max |eval| %.3f)\n", k, max_diff,
                max_abs);
    EXPECT_LT(max_diff, 1e-5);
    EXPECT_GT(max_abs, 0.1);  // a real signal, not zeros
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace mixsup::train
