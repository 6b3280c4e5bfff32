// Checkpoints: training N steps straight equals k steps, save, load into a fresh trainer, N - k
// more (parameters, running statistics and losses bit for bit, the data loader's RNG state
// carried as extra JSON); and every kind of bad file is refused with its own reason.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/testing/threads.hpp"
#include "mixsup/train/graph_trainer.hpp"

#include "toy_heatmap.hpp"

namespace mixsup::train {
namespace {

namespace fs = std::filesystem;

GraphTrainerConfig config() {
  GraphTrainerConfig c;
  c.replicas = 2;
  c.threads = mixsup::testing::usable_threads(2);
  c.seed = 21;
  c.schedule = {12, 0.02, 0.3, 10.0, 100.0};
  c.adam.weight_decay = 0.01;
  c.max_grad_norm = 5.0;
  return c;
}

double one_step(GraphTrainer& t, std::mt19937_64& data) {
  const test::ToyBatch batch(4, data);
  std::vector<nn::ConstTensor> views;
  const std::vector<nn::GraphInputs> in = test::split(batch, 2, views);
  return t.step(in, test::toy_loss(batch, 2));
}

std::vector<std::vector<float>> values(const GraphTrainer& t) {
  std::vector<std::vector<float>> v;
  for (const GraphParam& p : t.params()) {
    v.push_back(p.value);
  }
  return v;
}

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("mixsup_ckpt_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Checkpoint, ResumeGivesTheSameNumbersAsStraightTraining) {
  constexpr int kSteps = 10;
  constexpr int kSplit = 4;
  GraphTrainer straight(test::toy_graph(), config());
  std::mt19937_64 data(77);
  std::vector<double> straight_losses;
  for (int s = 0; s < kSteps; ++s) {
    straight_losses.push_back(one_step(straight, data));
  }

  const fs::path path = temp("resume.ckpt");
  std::vector<double> losses;
  {
    GraphTrainer first(test::toy_graph(), config());
    std::mt19937_64 loader(77);
    for (int s = 0; s < kSplit; ++s) {
      losses.push_back(one_step(first, loader));
    }
    std::ostringstream rng_state;
    rng_state << loader;
    const nlohmann::json extra = {{"loader", rng_state.str()}, {"epoch", 0}};
    first.save_checkpoint(path, extra.dump());
  }
  GraphTrainerConfig fresh_config = config();
  fresh_config.seed = 999;  // the checkpoint overrides the initialisation
  GraphTrainer resumed(test::toy_graph(), fresh_config);
  const nlohmann::json extra = nlohmann::json::parse(resumed.load_checkpoint(path));
  EXPECT_EQ(extra.at("epoch"), 0);
  EXPECT_EQ(resumed.steps_done(), kSplit);
  EXPECT_EQ(resumed.optimizer().steps(), kSplit);
  std::mt19937_64 loader;
  std::istringstream(extra.at("loader").get<std::string>()) >> loader;
  for (int s = kSplit; s < kSteps; ++s) {
    losses.push_back(one_step(resumed, loader));
  }
  EXPECT_EQ(losses, straight_losses);
  EXPECT_EQ(values(resumed), values(straight));
  EXPECT_EQ(resumed.last_grad_norm(), straight.last_grad_norm());
  EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
  fs::remove(path);
}

class CheckpointRefusal : public ::testing::Test {
 protected:
  void SetUp() override {
    GraphTrainer t(test::toy_graph(), config());
    std::mt19937_64 data(1);
    static_cast<void>(one_step(t, data));
    t.save_checkpoint(path_, R"({"k": 1})");
    std::ifstream is(path_, std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
  }
  void TearDown() override { fs::remove(path_); }

  // Loading `bytes` into a fresh trainer must fail, name the file, say `reason`, and leave the
  // trainer untouched.
  void expect_refused(const std::vector<char>& bytes, const std::string& reason,
                      const nn::Graph& graph = test::toy_graph()) {
    {
      std::ofstream os(path_, std::ios::binary | std::ios::trunc);
      os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    GraphTrainer t(graph, config());
    const std::vector<std::vector<float>> before = values(t);
    try {
      static_cast<void>(t.load_checkpoint(path_));
      ADD_FAILURE() << "accepted: " << reason;
    } catch (const CheckpointError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path_.string()), std::string::npos) << what;
      EXPECT_NE(what.find(reason), std::string::npos) << what;
    }
    EXPECT_EQ(values(t), before);
    EXPECT_EQ(t.steps_done(), 0);
  }

  fs::path path_ = temp("refuse.ckpt");
  std::vector<char> bytes_;
};

TEST_F(CheckpointRefusal, BadMagic) {
  std::vector<char> b = bytes_;
  b[0] = 'X';
  expect_refused(b, "bad magic");
}

TEST_F(CheckpointRefusal, WrongVersion) {
  std::vector<char> b = bytes_;
  b[8] = 9;
  expect_refused(b, "format version 9");
}

TEST_F(CheckpointRefusal, Truncated) {
  std::vector<char> b(bytes_.begin(), bytes_.end() - 10);
  expect_refused(b, "truncated");
  expect_refused(std::vector<char>(bytes_.begin(), bytes_.begin() + 20), "truncated");
}

TEST_F(CheckpointRefusal, Corrupt) {
  std::vector<char> b = bytes_;
  b[b.size() / 2] = static_cast<char>(b[b.size() / 2] ^ 0x10);
  expect_refused(b, "checksum");
}

TEST_F(CheckpointRefusal, AnotherGraph) {
  nn::Graph g;
  const int x = g.input("map", 1);
  g.mark_output(g.conv2d("conv1", x, 4, 3, 1));
  expect_refused(bytes_, "the graph has", g);
}

TEST(Checkpoint, MissingFileAndBadExtraAreErrors) {
  GraphTrainer t(test::toy_graph(), config());
  EXPECT_THROW(static_cast<void>(t.load_checkpoint(temp("absent.ckpt"))), CheckpointError);
  EXPECT_THROW(t.save_checkpoint(temp("x.ckpt"), "{not json"), CheckpointError);
  EXPECT_THROW(t.save_checkpoint(fs::path("/nonexistent/dir/x.ckpt")), CheckpointError);
}

}  // namespace
}  // namespace mixsup::train
