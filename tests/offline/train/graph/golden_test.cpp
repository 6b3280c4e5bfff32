// A few training steps of a graph holding every op kind, from a fixed seed, must give the
// parameters, losses and eval outputs recorded before the op registry of issue 22, bit for
// bit: refactors of the trainer's executor, backward or optimiser must not change a number.

#include "mixsup/testing/golden.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <span>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/train/graph_trainer.hpp"

#include "../nn/grad_check.hpp"

namespace mixsup::train {
namespace {

using nn::AlignedBuffer;
using nn::Shape;

using mixsup::testing::fnv1a;
using mixsup::testing::kFnvBasis;

// Recorded with the code before the op registry of issue 22 (dev preset, the 2-core x86-64
// build host); see mixsup/testing/golden.hpp for why the host matters.
constexpr std::uint64_t kRecordedHost = 0xb7e4b3ea33eb2affULL;

// Every OpKind, fused ReLU and plain layers, batch norm and bias, a node read twice.
nn::Graph every_op_graph() {
  nn::Graph g;
  const int pts = g.input("points", 4);
  const int pfn = g.linear("pfn", pts, 6);
  const int pm = g.pillar_max("pmax", pfn);
  const int bev = g.scatter_to_bev("scatter", pm, 6, 6);
  nn::LayerOptions plain;
  plain.activation = nn::Activation::none;
  const int c1 = g.relu("c1.act", g.conv2d("c1", bev, 4, 3, 1, plain));
  const int down = g.conv2d("down", c1, 4, 3, 2);
  const int up = g.sigmoid("up.act", g.conv_transpose2d("up", down, 4, 2, plain));
  const int cat = g.concat("cat", {c1, up, c1});
  nn::LayerOptions head;
  head.bias = true;
  head.batch_norm = false;
  head.activation = nn::Activation::none;
  head.bias_init = -0.5F;
  g.mark_output(g.conv2d("head", cat, 3, 1, 1, head));
  g.mark_output(g.linear("rows", pfn, 2, head));
  return g;
}

struct Frame {
  AlignedBuffer features;
  std::vector<std::int32_t> pillar_of_point;
  std::vector<nn::BevCoord> coords;
  nn::ConstTensor tensor;
  std::ptrdiff_t pillars;

  Frame(std::ptrdiff_t points, std::ptrdiff_t pillar_count, std::uint64_t seed)
      : features(test::random_buffer(static_cast<std::size_t>(points * 4), seed)),
        tensor(test::cview(features, Shape::matrix(points, 4))),
        pillars(pillar_count) {
    for (std::ptrdiff_t i = 0; i < points; ++i) {
      pillar_of_point.push_back(static_cast<std::int32_t>((i * 5) % pillar_count));
    }
    for (std::ptrdiff_t p = 0; p < pillar_count; ++p) {
      const std::ptrdiff_t cell = (p * 7) % 36;
      coords.push_back(
          {0, static_cast<std::int32_t>(cell / 6), static_cast<std::int32_t>(cell % 6)});
    }
  }
  [[nodiscard]] nn::GraphInputs inputs() const {
    return {std::span<const nn::ConstTensor>(&tensor, 1), pillar_of_point, coords, pillars, 1};
  }
};

TEST(GraphTrainerGolden, StepsAreBitIdenticalToTheRecordedRun) {
  GraphTrainerConfig c;
  c.replicas = 2;
  c.threads = 1;
  c.seed = 17;
  c.schedule.max_lr = 0.01;
  c.max_grad_norm = 5.0;
  GraphTrainer t(every_op_graph(), c);
  const Frame a(50, 18, 101);
  const Frame b(40, 15, 102);
  const std::vector<nn::GraphInputs> batch = {a.inputs(), b.inputs()};
  // Loss sum(R * Y) per output: its gradient is R, fixed per replica and output.
  std::vector<std::vector<AlignedBuffer>> r(2);
  const auto loss = [&](int replica, std::span<const nn::ConstTensor> outputs,
                        std::span<const nn::Tensor> grads) {
    auto& mine = r[static_cast<std::size_t>(replica)];
    double sum = 0.0;
    for (std::size_t k = 0; k < outputs.size(); ++k) {
      if (mine.size() <= k) {
        mine.push_back(test::random_buffer(outputs[k].size(),
                                           static_cast<std::uint64_t>(200 + 10 * replica) + k));
      }
      sum += test::dot(mine[k].span(), outputs[k].span());
      std::copy_n(mine[k].data(), grads[k].size(), grads[k].data());
    }
    return sum;
  };
  std::uint64_t h = kFnvBasis;
  for (int s = 0; s < 3; ++s) {
    const double l = t.step(batch, loss);
    h = fnv1a(&l, sizeof(l), h);
    const double norm = t.last_grad_norm();
    h = fnv1a(&norm, sizeof(norm), h);
  }
  std::uint64_t params = kFnvBasis;
  for (const GraphParam& p : t.params()) {
    params = fnv1a(p.value, params);
  }
  std::uint64_t eval = kFnvBasis;
  for (const nn::ConstTensor& o : t.forward_eval(a.inputs())) {
    eval = fnv1a(o.span(), eval);
  }
  std::printf("  losses 0x%016llx params 0x%016llx eval 0x%016llx\n",
              static_cast<unsigned long long>(h), static_cast<unsigned long long>(params),
              static_cast<unsigned long long>(eval));
  const std::uint64_t host = mixsup::testing::host_fingerprint();
  if (host != kRecordedHost) {
    GTEST_SKIP() << "golden values recorded on another host (fingerprint 0x" << std::hex << host
                 << "); record them anew from a build of unchanged code";
  }
  EXPECT_EQ(h, 0x747a04e05291538cULL);
  EXPECT_EQ(params, 0xa14d9c150443b20aULL);
  EXPECT_EQ(eval, 0xc2a34870c95f2264ULL);
}

}  // namespace
}  // namespace mixsup::train
