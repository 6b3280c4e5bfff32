// The forward registration table: one entry per OpKind at its index, and the parameter shapes
// the Graph's lists come from.

#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/graph.hpp"
#include "mixsup/nn/op.hpp"

namespace mixsup::nn {
namespace {

TEST(OpRegistry, EveryKindHasItsOwnCompleteEntry) {
  EXPECT_NO_THROW(check_op_registry());
  for (std::size_t k = 0; k < kOpKindCount; ++k) {
    const auto kind = static_cast<OpKind>(k);
    const OpDef& d = op_def(kind);
    EXPECT_EQ(d.kind, kind);
    ASSERT_NE(d.name, nullptr);
    EXPECT_FALSE(std::string_view(d.name).empty());
    EXPECT_NE(d.plan, nullptr) << d.name;
    EXPECT_EQ(d.forward == nullptr, kind == OpKind::input) << d.name;
  }
}

TEST(OpRegistry, ExactlyTheLayersWithWeightsRegisterAWeightShape) {
  Graph g;
  const int in = g.input("in", 3);
  const int lin = g.linear("lin", in, 5);
  const int conv = g.conv2d("conv", g.relu("relu", lin), 4, 3, 2);
  const int up = g.conv_transpose2d("up", conv, 2, 2);
  g.mark_output(g.sigmoid("sig", g.concat("cat", {up, up})));
  for (const Node& n : g.nodes()) {
    const bool weights =
        n.op == OpKind::linear || n.op == OpKind::conv2d || n.op == OpKind::conv_transpose2d;
    EXPECT_EQ(n.has_weights(), weights) << n.name;
  }
  const std::vector<ParamSpec> frozen = g.frozen_params();
  ASSERT_EQ(frozen.size(), 6U);
  EXPECT_EQ(frozen[0].shape, (std::vector<std::int64_t>{3, 5}));
  EXPECT_EQ(frozen[2].shape, (std::vector<std::int64_t>{3, 3, 5, 4}));
  EXPECT_EQ(frozen[4].shape, (std::vector<std::int64_t>{4, 2, 2, 2}));
}

}  // namespace
}  // namespace mixsup::nn
