#pragma once
// A GoogleTest fixture for "allocates nothing" suites: skips, rather than passes vacuously,
// in builds whose sanitizer owns the allocator.

#include <gtest/gtest.h>

#include "mixsup/testing/alloc_counter.hpp"

namespace mixsup::testing {

class HeapCountingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!counting_available()) {
      GTEST_SKIP() << "the sanitizer owns the allocator in this build";
    }
  }
};

}  // namespace mixsup::testing
