// GraphTrainer: initialisation, the composed backward against finite differences, and the
// data-parallel reduction (numbers depend on the replica count, not on the thread count).

#include "mixsup/train/graph_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/testing/threads.hpp"
#include "mixsup/train/init.hpp"

#include "../nn/grad_check.hpp"
#include "toy_heatmap.hpp"

namespace mixsup::train {
namespace {

using nn::AlignedBuffer;
using nn::Shape;

// points -> linear+BN -> pillar_max -> scatter -> conv3x3+BN -> sigmoid -> conv s2+BN ->
// convT s2+BN -> concat with the full-resolution map -> 1x1 head with bias: every op the
// detector uses, c1 read by two later nodes. Inner layers take no ReLU here: with batch norm
// over a few rows, central differences across ReLU kinks are off by percent (measured: 1e-1 at
// a step of 1e-2), while float noise forbids much smaller steps; ReLU's backward has its own
// check in train_nn_test, and the sigmoid node keeps a non-linear element in the chain.
nn::Graph composed_graph() {
  nn::Graph g;
  nn::LayerOptions linear_bn;
  linear_bn.activation = nn::Activation::none;
  const int pts = g.input("points", 4);
  const int pfn = g.linear("pfn", pts, 6, linear_bn);
  const int pm = g.pillar_max("pmax", pfn);
  const int bev = g.scatter_to_bev("scatter", pm, 6, 6);
  const int c1 = g.sigmoid("c1.act", g.conv2d("c1", bev, 4, 3, 1, linear_bn));
  const int down = g.conv2d("down", c1, 4, 3, 2, linear_bn);
  const int up = g.conv_transpose2d("up", down, 4, 2, linear_bn);
  const int cat = g.concat("cat", {c1, up});
  nn::LayerOptions head;
  head.bias = true;
  head.batch_norm = false;
  head.activation = nn::Activation::none;
  g.mark_output(g.conv2d("head", cat, 3, 1, 1, head));
  return g;
}

struct PointFrame {
  AlignedBuffer features;
  std::vector<std::int32_t> pillar_of_point;
  std::vector<nn::BevCoord> coords;
  nn::ConstTensor tensor;
  std::ptrdiff_t pillars;

  PointFrame(std::ptrdiff_t points, std::ptrdiff_t pillar_count, std::uint64_t seed)
      : features(test::random_buffer(static_cast<std::size_t>(points * 4), seed)),
        tensor(test::cview(features, Shape::matrix(points, 4))),
        pillars(pillar_count) {
    for (std::ptrdiff_t i = 0; i < points; ++i) {
      pillar_of_point.push_back(static_cast<std::int32_t>(i % pillar_count));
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

GraphTrainerConfig single() {
  GraphTrainerConfig c;
  c.replicas = 1;
  c.threads = 1;
  c.seed = 3;
  return c;
}

TEST(GraphTrainer, InitialisesFromTheSeedAndTheNodeOptions) {
  GraphTrainer a(test::toy_graph(), single());
  GraphTrainer b(test::toy_graph(), single());
  EXPECT_EQ(a.param("conv1.weight").value, b.param("conv1.weight").value);
  // Each layer its own stream: conv2 does not start with conv1's numbers.
  const std::vector<float>& w1 = a.param("conv1.weight").value;
  EXPECT_FALSE(std::equal(w1.begin(), w1.end(), a.param("conv2.weight").value.begin()));
  // Kaiming normal: std sqrt(2 / fan_in) with fan_in = 3 * 3 * 8 for conv2.
  const std::vector<float>& w = a.param("conv2.weight").value;
  double sq = 0.0;
  for (const float v : w) {
    sq += static_cast<double>(v) * v;
  }
  EXPECT_NEAR(std::sqrt(sq / static_cast<double>(w.size())), std::sqrt(2.0 / 72.0), 0.03);
  for (const float v : a.param("heatmap.bias").value) {
    EXPECT_FLOAT_EQ(v, -2.1972246F);
  }
  EXPECT_EQ(a.param("conv1.bn.var").value, std::vector<float>(8, 1.0F));
  EXPECT_TRUE(a.param("conv1.bn.var").grad.empty());
  EXPECT_FALSE(a.param("conv1.bn.var").trainable);
  EXPECT_TRUE(a.param("conv1.weight").decay);
  EXPECT_FALSE(a.param("conv1.bn.gamma").decay);
  EXPECT_FALSE(a.param("heatmap.bias").decay);
  EXPECT_EQ(a.optimizer().size(), 8U);  // 2 x (weight, gamma, beta) + head weight and bias
  GraphTrainerConfig other = single();
  other.seed = 4;
  GraphTrainer c(test::toy_graph(), other);
  EXPECT_NE(a.param("conv1.weight").value, c.param("conv1.weight").value);
  EXPECT_THROW(static_cast<void>(a.param("conv3.weight")), TrainError);
}

// Loss sum(R * Y) over the head's output; every trainable tensor against central differences
// (step 3e-3) of the float training-form forward, batch statistics included. Measured errors
// 1e-5 .. 2.5e-4.
TEST(GraphTrainer, ComposedBackwardMatchesFiniteDifferences) {
  GraphTrainer t(composed_graph(), single());
  // Non-trivial batch-norm affine parameters and head bias.
  std::uint64_t seed = 40;
  for (const char* name : {"pfn.bn.gamma", "c1.bn.gamma", "down.bn.gamma", "up.bn.gamma"}) {
    const AlignedBuffer v = test::random_buffer(t.param(name).value.size(), seed++, 0.5, 1.5);
    std::copy_n(v.data(), v.size(), t.param(name).value.begin());
  }
  for (const char* name :
       {"pfn.bn.beta", "c1.bn.beta", "down.bn.beta", "up.bn.beta", "head.bias"}) {
    const AlignedBuffer v = test::random_buffer(t.param(name).value.size(), seed++, -0.5, 0.5);
    std::copy_n(v.data(), v.size(), t.param(name).value.begin());
  }
  const PointFrame frame(60, 20, 7);
  const Shape out_s{1, 6, 6, 3};
  const AlignedBuffer r = test::random_buffer(out_s.size(), 8);
  const auto loss = [&]() {
    t.forward_train(0, frame.inputs());
    return test::dot(r.span(), t.outputs(0)[0].span());
  };
  t.zero_replica_gradients(0);
  t.forward_train(0, frame.inputs());
  const nn::ConstTensor dy = test::cview(r, out_s);
  t.backward(0, {&dy, 1});
  for (const GraphParam& p : t.params()) {
    if (!p.trainable) {
      continue;
    }
    const std::vector<float> analytic(t.replica_gradient(0, p.name).begin(),
                                      t.replica_gradient(0, p.name).end());
    const std::vector<double> numeric = test::numeric_gradient(t.param(p.name).value, loss, 3e-3F);
    const double err = test::relative_error(analytic, numeric);
    EXPECT_GT(test::norm(numeric), 1e-3) << p.name;
    EXPECT_LT(err, test::kMaxRelativeError) << p.name;
    std::printf("  %-16s relative error %.2e\n", p.name.c_str(), err);
  }
}

// The same batch, R = 2, on one thread and on two: identical parameters and losses, bit for bit.
TEST(GraphTrainer, ReplicasGiveTheSameNumbersOnAnyThreadCount) {
  if (!mixsup::testing::threads_work()) {
    GTEST_SKIP() << "this emulator cannot start threads (qemu-user hangs on this host)";
  }
  const auto train = [](int threads) {
    GraphTrainerConfig c;
    c.replicas = 2;
    c.threads = threads;
    c.seed = 9;
    c.schedule.max_lr = 0.01;
    GraphTrainer t(test::toy_graph(), c);
    std::mt19937_64 data(5);
    std::vector<double> losses;
    for (int s = 0; s < 4; ++s) {
      const test::ToyBatch batch(4, data);
      std::vector<nn::ConstTensor> views;
      const std::vector<nn::GraphInputs> in = test::split(batch, 2, views);
      losses.push_back(t.step(in, test::toy_loss(batch, 2)));
    }
    std::vector<std::vector<float>> values;
    for (const GraphParam& p : t.params()) {
      values.push_back(p.value);
    }
    return std::make_pair(losses, values);
  };
  const auto one = train(1);
  const auto two = train(2);
  EXPECT_EQ(one.first, two.first);
  EXPECT_EQ(one.second, two.second);
  EXPECT_NE(one.first.front(), one.first.back());  // it did train
}

// Two replicas each see their half; the shared gradient is their sum in replica order.
TEST(GraphTrainer, SharedGradientIsTheReplicaSum) {
  GraphTrainerConfig c;
  c.replicas = 2;
  c.threads = mixsup::testing::usable_threads(2);
  GraphTrainer t(test::toy_graph(), c);
  std::mt19937_64 data(6);
  const test::ToyBatch batch(4, data);
  std::vector<nn::ConstTensor> views;
  const std::vector<nn::GraphInputs> in = test::split(batch, 2, views);
  static_cast<void>(t.step(in, test::toy_loss(batch, 2)));
  // step() already applied Adam; the shared gradient stays what was reduced.
  for (const GraphParam& p : t.params()) {
    if (!p.trainable) {
      continue;
    }
    const std::span<const float> g0 = t.replica_gradient(0, p.name);
    const std::span<const float> g1 = t.replica_gradient(1, p.name);
    bool differ = false;
    for (std::size_t k = 0; k < p.grad.size(); ++k) {
      EXPECT_EQ(p.grad[k], g0[k] + g1[k]) << p.name;
      differ = differ || g0[k] != g1[k];
    }
    EXPECT_TRUE(differ) << p.name;
  }
  // Running statistics moved from their initial 0 / 1 by momentum 0.01.
  const std::vector<float>& mean = t.param("conv1.bn.mean").value;
  EXPECT_TRUE(std::any_of(mean.begin(), mean.end(), [](float v) { return v != 0.0F; }));
  EXPECT_EQ(t.steps_done(), 1);
}

TEST(GraphTrainer, RefusesBadUse) {
  EXPECT_THROW(GraphTrainer(nn::Graph{}, single()), TrainError);  // no outputs
  GraphTrainerConfig bad = single();
  bad.replicas = 0;
  EXPECT_THROW(GraphTrainer(test::toy_graph(), bad), TrainError);
  GraphTrainer t(test::toy_graph(), single());
  const nn::ConstTensor none;
  EXPECT_THROW(t.backward(0, {&none, 1}), TrainError);  // before forward
  std::mt19937_64 data(1);
  const test::ToyBatch batch(2, data);
  std::vector<nn::ConstTensor> views;
  const std::vector<nn::GraphInputs> in = test::split(batch, 2, views);
  EXPECT_THROW(static_cast<void>(t.step(in, test::toy_loss(batch, 2))), TrainError);  // 2 for 1
}

}  // namespace
}  // namespace mixsup::train
