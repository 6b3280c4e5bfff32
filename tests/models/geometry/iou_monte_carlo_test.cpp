// Checks the polygon-clipping IoU against an estimate that shares none of its code: jittered
// (stratified) random samples over box a, each tested for membership in box b in b's own frame.

#include <cmath>

#include <gtest/gtest.h>

#include "mixsup/geometry/iou.hpp"

#include "random_boxes.hpp"

namespace mixsup::geometry {
namespace {

using testing::nearby_box;
using testing::random_box;
using testing::Rng;

bool inside(double px, double py, const Box& b) {
  const double c = std::cos(static_cast<double>(b.yaw));
  const double s = std::sin(static_cast<double>(b.yaw));
  const double dx = px - b.x;
  const double dy = py - b.y;
  return std::fabs(c * dx + s * dy) <= 0.5 * b.l && std::fabs(c * dy - s * dx) <= 0.5 * b.w;
}

// One uniform sample in each cell of a strata x strata grid laid over a in a's frame: the
// error shrinks much faster than with plain sampling for the same count.
double monte_carlo_bev_iou(const Box& a, const Box& b, Rng& rng, int strata) {
  const double c = std::cos(static_cast<double>(a.yaw));
  const double s = std::sin(static_cast<double>(a.yaw));
  long hits = 0;
  for (int i = 0; i < strata; ++i) {
    for (int j = 0; j < strata; ++j) {
      const double u = ((i + rng.uniform(0.0, 1.0)) / strata - 0.5) * a.l;
      const double v = ((j + rng.uniform(0.0, 1.0)) / strata - 0.5) * a.w;
      hits += inside(a.x + c * u - s * v, a.y + s * u + c * v, b) ? 1 : 0;
    }
  }
  const double area_a = static_cast<double>(a.l) * a.w;
  const double area_b = static_cast<double>(b.l) * b.w;
  const double inter = area_a * static_cast<double>(hits) / (static_cast<double>(strata) * strata);
  return inter / (area_a + area_b - inter);
}

TEST(IouMonteCarloTest, AgreesOnThousandSeededPairs) {
  Rng rng(20241);
  double worst = 0.0;
  int overlapping = 0;
  for (int pair = 0; pair < 1000; ++pair) {
    const Box a = random_box(rng);
    const Box b = nearby_box(rng, a);
    const double estimate = monte_carlo_bev_iou(a, b, rng, 160);
    const double exact = iou_bev(a, b);
    worst = std::max(worst, std::fabs(estimate - exact));
    overlapping += exact > 0.05 ? 1 : 0;
    ASSERT_NEAR(exact, estimate, 0.005) << "pair " << pair;
  }
  EXPECT_GT(overlapping, 300) << "most pairs should overlap, or the check proves little";
  RecordProperty("worst_abs_error", std::to_string(worst));
}

}  // namespace
}  // namespace mixsup::geometry
