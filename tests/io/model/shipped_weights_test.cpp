// The shipped weights through the frozen detector on a fixed synthetic frame: the raw head
// outputs and the detections must hash to what the code gave when these values were recorded
// (before the op registry of issue 22). Any change in a kernel, in the order of the graph's
// ops or in how a weight is bound shows here, so refactors of the executors stay bit-exact.

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/inference.hpp"
#include "mixsup/geometry/point.hpp"
#include "mixsup/model/detector_file.hpp"
#include "mixsup/testing/golden.hpp"

namespace mixsup::model {
namespace {

using mixsup::testing::fnv1a;

// Recorded with the code before the op registry of issue 22 (dev preset, the 2-core x86-64
// build host); see mixsup/testing/golden.hpp for why the host matters.
constexpr std::uint64_t kRecordedHost = 0xb7e4b3ea33eb2affULL;

std::uint64_t hash_tensor(const nn::ConstTensor& t) {
  return fnv1a(t.span());
}

// Its own generator, not <random>'s distributions, whose numbers differ between libraries.
struct Lcg {
  std::uint64_t state;
  float uniform(float lo, float hi) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const auto u = static_cast<float>(state >> 40U) / static_cast<float>(1U << 24U);
    return lo + (hi - lo) * u;
  }
};

// Sparse ground clutter plus three dense car-sized blobs, so the heads see objects.
std::vector<geometry::Point> synthetic_frame() {
  Lcg rng{20261218};
  std::vector<geometry::Point> points;
  for (int i = 0; i < 6000; ++i) {
    points.push_back({rng.uniform(0.0F, 69.0F), rng.uniform(-39.0F, 39.0F),
                      rng.uniform(-1.8F, -1.5F), rng.uniform(0.0F, 0.4F)});
  }
  const float centres[3][2] = {{12.0F, -3.0F}, {25.0F, 6.0F}, {40.0F, -10.0F}};
  for (const auto& c : centres) {
    for (int i = 0; i < 600; ++i) {
      points.push_back({c[0] + rng.uniform(-2.0F, 2.0F), c[1] + rng.uniform(-0.9F, 0.9F),
                        rng.uniform(-1.7F, -0.2F), rng.uniform(0.1F, 0.9F)});
    }
  }
  return points;
}

TEST(ShippedWeights, FrozenDetectorOutputsAreBitIdenticalToTheRecordedOnes) {
  FrozenDetector model;
  ASSERT_TRUE(load_frozen_detector(MIXSUP_SHIPPED_WEIGHTS, model).ok());
  detectors::Inference inference(model.config, model.graph);
  std::string problem;
  ASSERT_EQ(inference.bind(
                [&](std::string_view name) {
                  const weights::TensorInfo* t = model.file.find(name);
                  return t == nullptr ? std::span<const float>{} : t->floats();
                },
                &problem),
            nn::Status::ok)
      << problem;
  detectors::InferenceStorage storage(inference);
  const std::vector<geometry::Point> frame = synthetic_frame();
  const detectors::InferenceResult r = inference.run(frame, storage.buffers());
  ASSERT_EQ(r.status, nn::Status::ok);

  const std::uint64_t heatmap = hash_tensor(inference.heatmap());
  const std::uint64_t regression = hash_tensor(inference.regression());
  const std::uint64_t direction =
      inference.direction().data() == nullptr ? 0 : hash_tensor(inference.direction());
  std::uint64_t detections = mixsup::testing::kFnvBasis;
  for (const detectors::Detection& d : r.detections) {
    detections = fnv1a(&d.box, sizeof(d.box), detections);
    detections = fnv1a(&d.cls, sizeof(d.cls), detections);
    detections = fnv1a(&d.score, sizeof(d.score), detections);
  }
  std::printf(
      "  heatmap 0x%016llx regression 0x%016llx direction 0x%016llx\n"
      "  %zu detections 0x%016llx\n",
      static_cast<unsigned long long>(heatmap), static_cast<unsigned long long>(regression),
      static_cast<unsigned long long>(direction), r.detections.size(),
      static_cast<unsigned long long>(detections));
  const std::uint64_t host = mixsup::testing::host_fingerprint();
  if (host != kRecordedHost) {
    GTEST_SKIP() << "golden values recorded on another host (fingerprint 0x" << std::hex << host
                 << "); record them anew from a build of unchanged code";
  }
  EXPECT_EQ(heatmap, 0x1d2e6da8f0bcc88bULL);
  EXPECT_EQ(regression, 0x981c9cc80cbe079fULL);
  EXPECT_EQ(direction, 0x0ULL);  // this model has no direction head
  EXPECT_EQ(r.detections.size(), 24U);
  EXPECT_EQ(detections, 0x0ff7432657a8998eULL);
}

}  // namespace
}  // namespace mixsup::model
