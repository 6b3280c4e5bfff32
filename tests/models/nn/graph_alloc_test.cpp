// FrozenGraph::run is the runtime's per-frame call: after planning and binding it must not
// touch the heap, whatever the frame's point and pillar counts (within the capacity).

#include <gtest/gtest.h>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/frozen_graph.hpp"
#include "mixsup/testing/alloc_counter.hpp"
#include "mixsup/testing/heap_counting_test.hpp"

#include "graph_fixture.hpp"

namespace mixsup::nn {
namespace {

using mixsup::testing::CountHeapCalls;
using mixsup::testing::HeapCounts;

using GraphAllocTest = mixsup::testing::HeapCountingTest;

TEST_F(GraphAllocTest, RunAllocatesNothingAfterBind) {
  const Graph g = testing::detector_like_graph();
  FrozenGraph net(g, {400, 120, 2, {}});
  const testing::RandomWeights w(g, 11);
  ASSERT_EQ(net.bind(w.named), Status::ok);
  AlignedBuffer ws(net.plan().total_floats());
  const testing::RandomFrame small(50, 20, 1, 12);
  const testing::RandomFrame full(400, 120, 2, 13);
  const testing::RandomFrame too_big(401, 120, 2, 14);
  Status a = Status::invalid_argument;
  Status b = Status::invalid_argument;
  Status c = Status::ok;
  HeapCounts counts;
  {
    CountHeapCalls scope;
    a = net.run(small.inputs(), ws.span());
    b = net.run(full.inputs(), ws.span());
    c = net.run(too_big.inputs(), ws.span());  // the error path allocates nothing either
    counts = scope.counts();
  }
  EXPECT_EQ(a, Status::ok);
  EXPECT_EQ(b, Status::ok);
  EXPECT_EQ(c, Status::buffer_too_small);
  EXPECT_EQ(counts.total(), 0U);
}

}  // namespace
}  // namespace mixsup::nn
