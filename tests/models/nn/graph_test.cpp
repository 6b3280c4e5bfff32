// The network container: declaration, shape inference, parameter lists, the frozen plan's
// buffer reuse and FrozenGraph's run against the layer kernels called by hand.

#include "mixsup/nn/graph.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/frozen_graph.hpp"
#include "mixsup/nn/layers.hpp"
#include "mixsup/nn/pillars.hpp"

#include "graph_fixture.hpp"

namespace mixsup::nn {
namespace {

using testing::detector_like_graph;
using testing::RandomFrame;
using testing::RandomWeights;

TEST(Graph, BuildersRefuseBadDeclarations) {
  Graph g;
  const int in = g.input("x", 4);
  EXPECT_THROW(g.input("x", 3), std::invalid_argument);             // duplicate
  EXPECT_THROW(g.linear("l", 7, 8), std::invalid_argument);         // unknown input
  EXPECT_THROW(g.conv2d("c", in, 8, 9, 1), std::invalid_argument);  // kernel
  EXPECT_THROW(g.conv2d("c", in, 0, 3, 1), std::invalid_argument);  // channels
  EXPECT_THROW(g.concat("cat", {}), std::invalid_argument);
  EXPECT_THROW(g.scatter_to_bev("s", in, 0, 4), std::invalid_argument);
  EXPECT_THROW(g.mark_output(in), std::invalid_argument);
  const int p = g.pillar_max("p", in);
  EXPECT_THROW(g.pillar_max("p2", p), std::invalid_argument);  // one pillar index per graph
  EXPECT_EQ(g.find("p"), p);
  EXPECT_EQ(g.find("nope"), -1);
  EXPECT_EQ(g.nodes().size(), 2U);  // refused builders added nothing
}

TEST(Graph, ParameterListsFollowTheNamingConvention) {
  const Graph g = detector_like_graph();
  const std::vector<ParamSpec> train = g.training_params();
  const std::vector<ParamSpec> frozen = g.frozen_params();
  const auto shape_of = [](const std::vector<ParamSpec>& specs, const std::string& name) {
    for (const ParamSpec& s : specs) {
      if (s.name == name) {
        return s.shape;
      }
    }
    return std::vector<std::int64_t>{};
  };
  EXPECT_EQ(shape_of(train, "pfn.weight"), (std::vector<std::int64_t>{9, 16}));
  EXPECT_EQ(shape_of(train, "pfn.bn.var"), (std::vector<std::int64_t>{16}));
  EXPECT_TRUE(shape_of(train, "pfn.bias").empty());  // BN follows: no bias in training
  EXPECT_EQ(shape_of(frozen, "pfn.bias"), (std::vector<std::int64_t>{16}));  // folded shift
  EXPECT_TRUE(shape_of(frozen, "pfn.bn.gamma").empty());
  EXPECT_EQ(shape_of(train, "block2.0.weight"), (std::vector<std::int64_t>{3, 3, 16, 32}));
  EXPECT_EQ(shape_of(train, "up2.weight"), (std::vector<std::int64_t>{32, 2, 2, 16}));
  EXPECT_EQ(shape_of(train, "head.heatmap.bias"), (std::vector<std::int64_t>{3}));
  EXPECT_TRUE(shape_of(train, "head.heatmap.bn.gamma").empty());
  // 9 layers: 7 with BN (weight + 4 BN tensors), 2 heads (weight + bias).
  EXPECT_EQ(train.size(), 7U * 5U + 2U * 2U);
  EXPECT_EQ(frozen.size(), 9U * 2U);
}

TEST(Graph, ShapeInference) {
  const Graph g = detector_like_graph();
  std::vector<LayerPlan> plans(g.nodes().size());
  const Shape points = Shape::matrix(100, testing::kPointC);
  ASSERT_EQ(g.plan({&points, 1}, 30, 2, plans), Status::ok);
  const auto out = [&](const char* name) {
    return plans[static_cast<std::size_t>(g.find(name))].output;
  };
  EXPECT_EQ(out("pfn"), Shape::matrix(100, 16));
  EXPECT_EQ(out("pillar_max"), Shape::matrix(30, 16));
  EXPECT_EQ(out("scatter"), (Shape{2, 16, 16, 16}));
  EXPECT_EQ(out("block2.0"), (Shape{2, 8, 8, 32}));
  EXPECT_EQ(out("up2"), (Shape{2, 16, 16, 16}));
  EXPECT_EQ(out("concat"), (Shape{2, 16, 16, 32}));
  EXPECT_EQ(out("head.reg"), (Shape{2, 16, 16, 8}));
  EXPECT_GT(plans[static_cast<std::size_t>(g.find("shared"))].scratch_floats, 0U);

  const Shape wrong_c = Shape::matrix(100, 4);
  int failed = -2;
  EXPECT_EQ(g.plan({&wrong_c, 1}, 30, 2, plans, &failed), Status::shape_mismatch);
  EXPECT_EQ(failed, 0);
  EXPECT_EQ(g.plan({}, 30, 2, plans), Status::shape_mismatch);  // no input shape
}

TEST(GraphPlan, ReusedBuffersNeverOverlapWhileLive) {
  const Graph g = detector_like_graph();
  const GraphPlan plan = plan_graph(g, {200, 64, 2, {}});
  const int n = static_cast<int>(plan.buffers.size());
  int shared_offsets = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const BufferPlan& x = plan.buffers[static_cast<std::size_t>(a)];
      const BufferPlan& y = plan.buffers[static_cast<std::size_t>(b)];
      if (x.floats == 0 || y.floats == 0) {
        continue;
      }
      const bool overlap_memory = x.offset < y.offset + y.floats && y.offset < x.offset + x.floats;
      // y is written at b; x is still needed there if its last reader is b or later.
      const bool overlap_time = x.last >= b;
      EXPECT_FALSE(overlap_memory && overlap_time) << x.name << " and " << y.name;
      shared_offsets += overlap_memory ? 1 : 0;
      EXPECT_LE(x.offset + x.floats, plan.activation_floats);
    }
  }
  // Reuse actually happened, and the outputs stay to the end.
  EXPECT_GT(shared_offsets, 0);
  EXPECT_LT(plan.activation_floats, plan.unshared_floats);
  EXPECT_EQ(plan.buffers[static_cast<std::size_t>(g.find("head.reg"))].last, n);
  EXPECT_EQ(plan.buffers[static_cast<std::size_t>(g.find("concat"))].shape, (Shape{2, 16, 16, 32}));
  EXPECT_EQ(plan.activation_floats % kAlignFloats, 0U);
  const std::string text = plan.to_string();
  EXPECT_NE(text.find("block2.1 "), std::string::npos);
  EXPECT_NE(text.find("total " + std::to_string(plan.total_floats())), std::string::npos);
}

TEST(GraphPlan, RefusesABadCapacity) {
  const Graph g = detector_like_graph();
  EXPECT_THROW(static_cast<void>(plan_graph(g, {0, 10, 1, {}})), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(plan_graph(g, {10, 10, 0, {}})), std::invalid_argument);
  EXPECT_THROW(static_cast<void>(plan_graph(g, {10, 10, 1, {Shape{}, Shape{}}})),
               std::invalid_argument);
}

// The same frame through FrozenGraph and through the kernels called one by one.
TEST(FrozenGraph, RunMatchesTheKernelsCalledByHand) {
  const Graph g = detector_like_graph();
  FrozenGraph net(g, {200, 64, 2, {}});
  const RandomWeights w(g, 5);
  ASSERT_EQ(net.bind(w.named), Status::ok);
  const RandomFrame frame(150, 40, 2, 6);
  AlignedBuffer ws(net.plan().total_floats());
  ASSERT_EQ(net.run(frame.inputs(), ws.span()), Status::ok);
  ASSERT_EQ(net.outputs().size(), 2U);

  const auto wt = [&](const std::string& name) {
    for (const NamedTensor& t : w.named) {
      if (t.name == name) {
        return t.data;
      }
    }
    return std::span<const float>{};
  };
  const auto cw = [&](const std::string& layer) {
    return ConvWeights{wt(layer + ".weight"), wt(layer + ".bias")};
  };
  AlignedBuffer scratch(1 << 20);
  const auto map = [](AlignedBuffer& b, Shape s) { return testing::view(b, s); };
  AlignedBuffer pfn(150 * 16), pm(40 * 16), bev(2 * 16 * 16 * 16), b1(2 * 16 * 16 * 16),
      b2a(2 * 8 * 8 * 32), b2b(2 * 8 * 8 * 32), u1(2 * 16 * 16 * 16), u2(2 * 16 * 16 * 16),
      cat(2 * 16 * 16 * 32), sh(2 * 16 * 16 * 16), hm(2 * 16 * 16 * 3), reg(2 * 16 * 16 * 8);
  const Conv2dParams c3r{3, 1, 1, Activation::relu};
  const Conv2dParams c3s2r{3, 2, 1, Activation::relu};
  const Conv2dParams c1{1, 1, 0, Activation::none};
  ASSERT_EQ(linear(frame.tensor, cw("pfn"), map(pfn, Shape::matrix(150, 16)), scratch.span(),
                   Activation::relu),
            Status::ok);
  ASSERT_EQ(pillar_max(map(pfn, Shape::matrix(150, 16)), frame.pillar_of_point,
                       map(pm, Shape::matrix(40, 16))),
            Status::ok);
  ASSERT_EQ(scatter_to_bev(map(pm, Shape::matrix(40, 16)), frame.coords, map(bev, {2, 16, 16, 16})),
            Status::ok);
  ASSERT_EQ(conv2d(c3r, map(bev, {2, 16, 16, 16}), cw("block1.0"), map(b1, {2, 16, 16, 16}),
                   scratch.span()),
            Status::ok);
  ASSERT_EQ(conv2d(c3s2r, map(b1, {2, 16, 16, 16}), cw("block2.0"), map(b2a, {2, 8, 8, 32}),
                   scratch.span()),
            Status::ok);
  ASSERT_EQ(
      conv2d(c3r, map(b2a, {2, 8, 8, 32}), cw("block2.1"), map(b2b, {2, 8, 8, 32}), scratch.span()),
      Status::ok);
  ASSERT_EQ(conv_transpose2d({1, Activation::relu}, map(b1, {2, 16, 16, 16}), cw("up1"),
                             map(u1, {2, 16, 16, 16}), scratch.span()),
            Status::ok);
  ASSERT_EQ(conv_transpose2d({2, Activation::relu}, map(b2b, {2, 8, 8, 32}), cw("up2"),
                             map(u2, {2, 16, 16, 16}), scratch.span()),
            Status::ok);
  const std::array<ConstTensor, 2> parts{map(u1, {2, 16, 16, 16}), map(u2, {2, 16, 16, 16})};
  ASSERT_EQ(concat_channels(parts, map(cat, {2, 16, 16, 32})), Status::ok);
  ASSERT_EQ(conv2d(c3r, map(cat, {2, 16, 16, 32}), cw("shared"), map(sh, {2, 16, 16, 16}),
                   scratch.span()),
            Status::ok);
  ASSERT_EQ(conv2d(c1, map(sh, {2, 16, 16, 16}), cw("head.heatmap"), map(hm, {2, 16, 16, 3}),
                   scratch.span()),
            Status::ok);
  ASSERT_EQ(conv2d(c1, map(sh, {2, 16, 16, 16}), cw("head.reg"), map(reg, {2, 16, 16, 8}),
                   scratch.span()),
            Status::ok);
  const ConstTensor got_hm = net.outputs()[0];
  const ConstTensor got_reg = net.outputs()[1];
  ASSERT_EQ(got_hm.shape(), (Shape{2, 16, 16, 3}));
  ASSERT_EQ(got_reg.shape(), (Shape{2, 16, 16, 8}));
  // Same kernels, same order of operations: bit-identical.
  EXPECT_TRUE(std::equal(got_hm.data(), got_hm.data() + got_hm.size(), hm.data()));
  EXPECT_TRUE(std::equal(got_reg.data(), got_reg.data() + got_reg.size(), reg.data()));
  float largest = 0.0F;
  for (std::size_t i = 0; i < reg.size(); ++i) {
    largest = std::max(largest, std::abs(reg[i]));
  }
  EXPECT_GT(largest, 1e-3F);  // not a vacuous all-zero comparison
}

TEST(FrozenGraph, ErrorsComeBackAsStatus) {
  const Graph g = detector_like_graph();
  FrozenGraph net(g, {200, 64, 2, {}});
  const RandomFrame frame(150, 40, 2, 6);
  AlignedBuffer ws(net.plan().total_floats() + kAlignFloats);
  EXPECT_EQ(net.run(frame.inputs(), ws.span()), Status::invalid_argument);  // not bound

  // A missing tensor and a wrong size are named; nothing gets bound.
  RandomWeights w(g, 5);
  std::vector<NamedTensor> partial(w.named.begin() + 1, w.named.end());
  std::string problem;
  EXPECT_EQ(net.bind(partial, &problem), Status::invalid_argument);
  EXPECT_NE(problem.find("pfn.weight"), std::string::npos) << problem;
  std::vector<NamedTensor> short_bias = w.named;
  short_bias[1].data = short_bias[1].data.first(3);
  EXPECT_EQ(net.bind(short_bias, &problem), Status::shape_mismatch);
  EXPECT_NE(problem.find("pfn.bias"), std::string::npos) << problem;
  EXPECT_FALSE(net.bound());
  ASSERT_EQ(net.bind(w.named), Status::ok);

  EXPECT_EQ(net.run(frame.inputs(), ws.span().first(net.plan().total_floats() - 1)),
            Status::buffer_too_small);
  EXPECT_EQ(net.run(frame.inputs(), ws.span().subspan(1)), Status::misaligned);
  // Over the capacity: more points than planned.
  const RandomFrame big(300, 40, 2, 7);
  EXPECT_EQ(net.run(big.inputs(), ws.span()), Status::buffer_too_small);
  EXPECT_EQ(net.failed_node(), g.find("pfn"));
  // A pillar index out of range.
  RandomFrame bad(150, 40, 2, 8);
  bad.pillar_of_point[3] = 45;
  EXPECT_EQ(net.run(bad.inputs(), ws.span()), Status::index_out_of_range);
  EXPECT_EQ(net.failed_node(), g.find("pillar_max"));
  // Fewer coordinates than pillars.
  RandomFrame few(150, 40, 2, 9);
  few.coords.resize(10);
  EXPECT_EQ(net.run(few.inputs(), ws.span()), Status::shape_mismatch);
  // And a good frame still runs afterwards.
  EXPECT_EQ(net.run(frame.inputs(), ws.span()), Status::ok);
}

}  // namespace
}  // namespace mixsup::nn
