#include "mixsup/detectors/decode.hpp"

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/aligned_buffer.hpp"

#include "small_config.hpp"

namespace mixsup::detectors {
namespace {

constexpr float kBackground = -9.0F;

float logit(float p) {
  return std::log(p / (1.0F - p));
}

struct Maps {
  explicit Maps(const Config& c)
      : config(c),
        h(c.head_height()),
        w(c.head_width()),
        heat(static_cast<std::size_t>(h * w * kNumClasses)),
        reg(static_cast<std::size_t>(h * w * kRegressionChannels)) {
    std::fill(heat.span().begin(), heat.span().end(), kBackground);
    const std::size_t n = decode_scratch_sizes(c).candidates;
    logits.resize(n);
    classes.resize(n);
    pixels.resize(n);
    order.resize(n);
    boxes.resize(n);
    scores.resize(n);
    nms_order.resize(n);
    keep.resize(n);
    footprints.resize(n);
  }
  // A peak with a box of the given size (metres: encoded against the class's prior) and yaw
  // regressed at (row, col).
  void peak(int row, int col, int cls, float p, float dx = 0.5F, float dy = 0.5F, float l = 4.0F,
            float wd = 1.8F, float yaw = 0.0F) {
    heat[static_cast<std::size_t>((row * w + col) * kNumClasses + cls)] = logit(p);
    float* r = reg.data() + (row * w + col) * kRegressionChannels;
    r[0] = dx;
    r[1] = dy;
    r[2] = -1.0F;
    const BoxSize& prior = config.decode.size_prior[static_cast<std::size_t>(cls)];
    r[3] = std::log(l / prior[0]);
    r[4] = std::log(wd / prior[1]);
    r[5] = std::log(1.5F / prior[2]);
    r[6] = std::sin(yaw);
    r[7] = std::cos(yaw);
  }
  DecodeResult run() {
    nn::ConstTensor ht;
    nn::ConstTensor rt;
    EXPECT_EQ(nn::make_view(std::as_const(heat).span(), {1, h, w, kNumClasses}, ht),
              nn::Status::ok);
    EXPECT_EQ(nn::make_view(std::as_const(reg).span(), {1, h, w, kRegressionChannels}, rt),
              nn::Status::ok);
    out.assign(static_cast<std::size_t>(config.decode.post_max), Detection{});
    return decode(config, ht, rt,
                  {logits, classes, pixels, order, boxes, scores, nms_order, keep, footprints},
                  out);
  }
  Config config;
  std::ptrdiff_t h;
  std::ptrdiff_t w;
  nn::AlignedBuffer heat;
  nn::AlignedBuffer reg;
  std::vector<float> logits;
  std::vector<std::int32_t> classes, pixels, order, nms_order, keep;
  std::vector<geometry::Box> boxes;
  std::vector<float> scores;
  std::vector<geometry::BevFootprint> footprints;
  std::vector<Detection> out;
};

TEST(Decode, NothingAboveTheThresholdGivesNothing) {
  Maps m(testing::small_config());
  m.peak(3, 3, 0, 0.09F);  // below the 0.1 threshold
  const DecodeResult r = m.run();
  EXPECT_EQ(r.status, nn::Status::ok);
  EXPECT_EQ(r.count, 0U);
}

TEST(Decode, APeakBecomesItsRegressedBox) {
  Maps m(testing::small_config());
  // Offsets beyond one cell: MixSup regresses to the true centre from the cluster-centre pixel.
  m.peak(10, 4, 2, 0.8F, /*dx=*/1.75F, /*dy=*/-0.25F, 1.8F, 0.6F, /*yaw=*/2.5F);
  const DecodeResult r = m.run();
  ASSERT_EQ(r.count, 1U);
  const Detection& d = m.out[0];
  EXPECT_EQ(d.cls, 2);
  EXPECT_NEAR(d.score, 0.8F, 1e-6);
  EXPECT_NEAR(d.box.x, 0.0F + (4 + 1.75F) * 0.64F, 1e-5);
  EXPECT_NEAR(d.box.y, -6.4F + (10 - 0.25F) * 0.64F, 1e-5);
  EXPECT_NEAR(d.box.z, -1.0F, 1e-6);
  EXPECT_NEAR(d.box.l, 1.8F, 1e-5);
  EXPECT_NEAR(d.box.w, 0.6F, 1e-5);
  EXPECT_NEAR(d.box.h, 1.5F, 1e-5);
  EXPECT_NEAR(d.box.yaw, 2.5F, 1e-5);
}

TEST(Decode, SizesAreTheDetectedClassesPriorTimesTheRegressedFactor) {
  Config c = testing::small_config();
  c.decode.size_prior = {{{4.0F, 2.0F, 1.5F}, {0.5F, 0.5F, 2.0F}, {2.0F, 0.5F, 1.0F}}};
  const std::array<float, kRegressionChannels> zero{};
  const geometry::Box car = decode_box(c, 0, 3, 3, zero);
  const geometry::Box cyclist = decode_box(c, 2, 3, 3, zero);
  EXPECT_FLOAT_EQ(car.l, 4.0F);
  EXPECT_FLOAT_EQ(car.w, 2.0F);
  EXPECT_FLOAT_EQ(car.h, 1.5F);
  EXPECT_FLOAT_EQ(cyclist.l, 2.0F);
  EXPECT_FLOAT_EQ(cyclist.h, 1.0F);
  std::array<float, kRegressionChannels> reg{};
  reg[3] = std::log(1.5F);
  reg[5] = -std::log(2.0F);
  const geometry::Box pedestrian = decode_box(c, 1, 3, 3, reg);
  EXPECT_NEAR(pedestrian.l, 0.75F, 1e-6);
  EXPECT_NEAR(pedestrian.w, 0.5F, 1e-6);
  EXPECT_NEAR(pedestrian.h, 1.0F, 1e-6);
  // Through decode(): the class of the heatmap peak picks the prior.
  Maps m(c);
  m.peak(5, 5, 1, 0.9F);
  m.reg[(5 * m.w + 5) * kRegressionChannels + 3] = 0.0F;
  ASSERT_EQ(m.run().count, 1U);
  EXPECT_FLOAT_EQ(m.out[0].box.l, 0.5F);
}

TEST(DecodeDirection, BinsAreHalfTurnsFromTheOffset) {
  constexpr float kPi = 3.14159265F;
  EXPECT_EQ(direction_bin(kDirectionOffset + 0.01F), 0);
  EXPECT_EQ(direction_bin(kDirectionOffset - 0.01F), 1);
  EXPECT_EQ(direction_bin(0.0F), 1);  // 0 lies below the offset: the half turn before it
  EXPECT_EQ(direction_bin(kPi / 2), 0);
  EXPECT_EQ(direction_bin(-kPi / 2), 1);
  EXPECT_EQ(direction_bin(kDirectionOffset + kPi + 0.01F), 1);
  for (const float yaw : {-3.0F, -1.5F, -0.2F, 0.0F, 0.3F, 1.2F, 2.9F}) {
    // A yaw keeps itself in its own bin and turns by half a turn into the other.
    EXPECT_NEAR(with_direction(yaw, direction_bin(yaw)), yaw, 1e-5) << yaw;
    const float other = with_direction(yaw, 1 - direction_bin(yaw));
    EXPECT_NEAR(std::fabs(std::remainder(other - yaw, 2 * kPi)), kPi, 1e-5) << yaw;
    EXPECT_NEAR(with_direction(yaw + kPi, direction_bin(yaw)), yaw, 1e-5) << yaw;
  }
}

TEST(DecodeDirection, TheDirectionOutputPicksTheHalfTurn) {
  Config c = testing::small_config();
  c.backbone.direction_bins = 2;
  Maps m(c);
  m.peak(10, 4, 0, 0.8F, 0.5F, 0.5F, 4.0F, 1.8F, /*yaw=*/0.3F);
  nn::AlignedBuffer dir(static_cast<std::size_t>(m.h * m.w * 2));
  std::fill(dir.span().begin(), dir.span().end(), 0.0F);
  float* at = dir.data() + (10 * m.w + 4) * 2;
  nn::ConstTensor ht;
  nn::ConstTensor rt;
  nn::ConstTensor dt;
  ASSERT_EQ(nn::make_view(std::as_const(m.heat).span(), {1, m.h, m.w, kNumClasses}, ht),
            nn::Status::ok);
  ASSERT_EQ(nn::make_view(std::as_const(m.reg).span(), {1, m.h, m.w, kRegressionChannels}, rt),
            nn::Status::ok);
  ASSERT_EQ(nn::make_view(std::as_const(dir).span(), {1, m.h, m.w, 2}, dt), nn::Status::ok);
  const auto run = [&] {
    m.out.assign(static_cast<std::size_t>(c.decode.post_max), Detection{});
    const DecodeResult r = decode(c, ht, rt, dt,
                                  {m.logits, m.classes, m.pixels, m.order, m.boxes, m.scores,
                                   m.nms_order, m.keep, m.footprints},
                                  m.out);
    EXPECT_EQ(r.count, 1U);
    return m.out[0].box.yaw;
  };
  at[0] = 0.0F;
  at[1] = 2.0F;  // bin 1, where 0.3 rad lies
  EXPECT_NEAR(run(), 0.3F, 1e-5);
  at[0] = 2.0F;  // bin 0: the same axis, facing the other way
  at[1] = 0.0F;
  EXPECT_NEAR(run(), 0.3F - 3.14159265F, 1e-5);
  // A model with a direction output and no direction map is refused, not guessed.
  m.out.assign(static_cast<std::size_t>(c.decode.post_max), Detection{});
  EXPECT_EQ(decode(c, ht, rt,
                   {m.logits, m.classes, m.pixels, m.order, m.boxes, m.scores, m.nms_order, m.keep,
                    m.footprints},
                   m.out)
                .status,
            nn::Status::shape_mismatch);
}

TEST(Decode, OnlyLocalMaximaAreCandidates) {
  Maps m(testing::small_config());
  m.peak(5, 5, 0, 0.9F);
  m.peak(5, 6, 0, 0.7F);  // a neighbour of a higher one: not a peak
  m.peak(5, 6, 1, 0.7F);  // another class at the same pixel: its own peak
  m.peak(12, 12, 0, 0.5F, 0.5F, 0.5F);
  m.peak(12, 13, 0, 0.5F, 0.5F, 0.5F);  // a tie: the lower index wins
  const DecodeResult r = m.run();
  EXPECT_EQ(r.candidates, 3U);
  ASSERT_EQ(r.count, 3U);
  EXPECT_NEAR(m.out[0].score, 0.9F, 1e-6);
  EXPECT_EQ(m.out[1].cls, 1);
  EXPECT_NEAR(m.out[2].box.x, (12 + 0.5F) * 0.64F, 1e-5);
}

TEST(Decode, SuppressesOverlapsWithinAClassOnly) {
  Maps m(testing::small_config());
  // Two cars one cell apart (not neighbours on the map, overlapping as boxes), and a cyclist
  // on top of the first car.
  m.peak(8, 8, 0, 0.9F, 0.5F, 0.5F);
  m.peak(8, 10, 0, 0.8F, -1.0F, 0.5F);
  m.peak(8, 8, 2, 0.6F, 0.5F, 0.5F, 1.8F, 0.6F);
  const DecodeResult r = m.run();
  EXPECT_EQ(r.candidates, 3U);
  ASSERT_EQ(r.count, 2U);
  EXPECT_EQ(m.out[0].cls, 0);
  EXPECT_NEAR(m.out[0].score, 0.9F, 1e-6);
  EXPECT_EQ(m.out[1].cls, 2);
}

TEST(Decode, CircleNmsUsesTheClassRadius) {
  Config c = testing::small_config();
  c.decode.nms = NmsKind::circle;
  c.decode.circle_radius = {2.0F, 0.5F, 0.5F};
  Maps m(c);
  m.peak(4, 4, 0, 0.9F);
  m.peak(4, 6, 0, 0.8F);  // 1.28 m away: within the car radius
  m.peak(14, 4, 1, 0.9F);
  m.peak(14, 6, 1, 0.8F);  // 1.28 m away: beyond the pedestrian radius
  const DecodeResult r = m.run();
  EXPECT_EQ(r.count, 3U);
}

TEST(Decode, KeepsTheBestPreMaxAndPostMax) {
  Maps m(testing::small_config());  // pre_max 8, post_max 4
  for (int i = 0; i < 10; ++i) {    // far apart: nothing suppresses anything
    m.peak(2 * (i % 5) + 1, 2 * (i / 5) * 4 + 1, 0, 0.2F + 0.05F * static_cast<float>(i), 0.5F,
           0.5F, 0.5F, 0.5F);
  }
  const DecodeResult r = m.run();
  EXPECT_EQ(r.candidates, 10U);
  ASSERT_EQ(r.count, 4U);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(m.out[i].score, 0.2F + 0.05F * static_cast<float>(9 - i), 1e-6);
  }
}

TEST(Decode, RefusesWrongShapesAndShortScratch) {
  Maps m(testing::small_config());
  m.keep.pop_back();
  EXPECT_EQ(m.run().status, nn::Status::scratch_too_small);
  Config other = testing::small_config();
  other.grid.x_max = 25.6F;
  m.config = other;
  EXPECT_EQ(m.run().status, nn::Status::shape_mismatch);
}

TEST(Decode, HugeLogSizesStayFinite) {
  Maps m(testing::small_config());
  m.peak(3, 3, 0, 0.9F, 0.5F, 0.5F, 1.0F, 1.0F);
  m.reg[static_cast<std::size_t>((3 * m.w + 3) * kRegressionChannels + 3)] = 1e30F;
  ASSERT_EQ(m.run().count, 1U);
  EXPECT_TRUE(std::isfinite(m.out[0].box.l));
}

}  // namespace
}  // namespace mixsup::detectors
