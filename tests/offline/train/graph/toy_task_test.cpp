// A small conv net learns the toy heatmap task (toy_heatmap.hpp) within a fixed number of
// steps, to a loss far below what it starts at, and two runs end on the same loss bit for bit.

#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/testing/threads.hpp"
#include "mixsup/train/graph_trainer.hpp"

#include "toy_heatmap.hpp"

namespace mixsup::train {
namespace {

constexpr int kSteps = 200;
constexpr int kBatch = 4;

struct ToyRun {
  double first_loss = 0.0;
  double final_loss = 0.0;  // mean over the last 10 steps
  double held_out = 0.0;    // eval form on fresh samples
};

ToyRun train_toy() {
  GraphTrainerConfig c;
  c.replicas = 2;
  c.threads = mixsup::testing::usable_threads(2);
  c.seed = 2024;
  c.schedule = {kSteps, 0.03, 0.3, 10.0, 100.0};
  c.max_grad_norm = 10.0;
  GraphTrainer t(test::toy_graph(), c);
  std::mt19937_64 data(31);
  ToyRun run;
  double tail = 0.0;
  for (int s = 0; s < kSteps; ++s) {
    const test::ToyBatch batch(kBatch, data);
    std::vector<nn::ConstTensor> views;
    const std::vector<nn::GraphInputs> in = test::split(batch, 2, views);
    const double loss = t.step(in, test::toy_loss(batch, 2));
    if (s == 0) {
      run.first_loss = loss;
    }
    if (s >= kSteps - 10) {
      tail += loss / 10.0;
    }
  }
  run.final_loss = tail;
  // Held-out samples through the eval form (running statistics), same loss.
  const test::ToyBatch held(8, data);
  const nn::ConstTensor x = held.input_view(0, 8);
  const std::span<const nn::ConstTensor> out = t.forward_eval({{&x, 1}, {}, {}, 0, 1});
  nn::AlignedBuffer g(out[0].size());
  nn::Tensor gv;
  static_cast<void>(nn::make_view(g.span(), out[0].shape(), gv));
  run.held_out = test::toy_loss(held, 1)(0, out, {&gv, 1});
  return run;
}

TEST(ToyTask, LearnsTheHeatmapDeterministically) {
  const ToyRun a = train_toy();
  const ToyRun b = train_toy();
  std::printf("  KL loss: first step %.5f, last 10 steps %.5f, held out (eval form) %.5f\n",
              a.first_loss, a.final_loss, a.held_out);
  EXPECT_LT(a.final_loss, 0.02);
  EXPECT_LT(a.final_loss, 0.1 * a.first_loss);
  EXPECT_LT(a.held_out, 0.03);
  EXPECT_EQ(a.final_loss, b.final_loss);
  EXPECT_EQ(a.held_out, b.held_out);
}

}  // namespace
}  // namespace mixsup::train
