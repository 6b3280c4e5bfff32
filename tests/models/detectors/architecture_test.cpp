#include "mixsup/detectors/architecture.hpp"

#include <gtest/gtest.h>

#include "small_config.hpp"

namespace mixsup::detectors {
namespace {

int input_of(const nn::Graph& g, std::string_view node) {
  const int id = g.find(node);
  EXPECT_GE(id, 0) << node;
  return id < 0 ? -1 : g.nodes()[static_cast<std::size_t>(id)].inputs.at(0);
}

TEST(Architecture, BothOutputsReadTheSharedHeadByDefault) {
  const nn::Graph g = build_graph(testing::small_config());
  EXPECT_EQ(g.find("head.box"), -1);
  EXPECT_EQ(input_of(g, kHeatmapOutput), g.find("head.shared"));
  EXPECT_EQ(input_of(g, kRegressionOutput), g.find("head.shared"));
}

TEST(Architecture, ABoxHeadGivesTheRegressionItsOwnConvolutionFromTheNeck) {
  Config c = testing::small_config();
  c.backbone.box_head_channels = 24;
  const nn::Graph g = build_graph(c);
  const int box = g.find("head.box");
  ASSERT_GE(box, 0);
  EXPECT_EQ(input_of(g, kRegressionOutput), box);
  EXPECT_EQ(input_of(g, kHeatmapOutput), g.find("head.shared"));
  EXPECT_EQ(input_of(g, "head.box"), g.find("neck"));
  EXPECT_EQ(g.nodes()[static_cast<std::size_t>(box)].channels, 24);
}

}  // namespace
}  // namespace mixsup::detectors
