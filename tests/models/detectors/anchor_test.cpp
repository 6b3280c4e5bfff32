// anchor-pillar: its config, graph, anchors, SECOND's residual encoding and the decoder.

#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/detectors/anchor_decode.hpp"
#include "mixsup/detectors/anchors.hpp"
#include "mixsup/detectors/architecture.hpp"
#include "mixsup/geometry/iou.hpp"
#include "mixsup/nn/aligned_buffer.hpp"

#include "small_config.hpp"

namespace mixsup::detectors {
namespace {

constexpr float kHalfTurn = 3.14159265F;

Config small_anchor_config() {
  Config c = testing::small_config();
  c.architecture = Architecture::anchor_pillar;
  c.backbone.direction_bins = 2;
  return c;
}

TEST(AnchorConfig, TheArchitectureIsValidatedAndNamed) {
  Config c = small_anchor_config();
  EXPECT_EQ(validate(c), "");
  EXPECT_EQ(architecture_name(c.architecture), "anchor-pillar");
  EXPECT_EQ(architecture_name(Config{}.architecture), "centerpoint-pillar");
  c.backbone.direction_bins = 0;
  EXPECT_NE(validate(c).find("direction_bins 2"), std::string_view::npos);
  c.backbone.direction_bins = 2;
  c.architecture = static_cast<Architecture>(7);
  EXPECT_NE(validate(c).find("architecture"), std::string_view::npos);
  // The thresholds: matched above unmatched, cluster positive above cluster negative.
  for (std::size_t k = 0; k < kNumClasses; ++k) {
    EXPECT_GT(kAnchorMatched[k], kAnchorUnmatched[k]);
    EXPECT_GT(kClusterPositive[k], kClusterNegative[k]);
  }
}

TEST(AnchorGraph, HasTheThreeAnchorOutputsAtTheHeadsShape) {
  const Config c = small_anchor_config();
  const nn::Graph g = build_graph(c);
  const std::vector<int> outputs = g.outputs();
  ASSERT_EQ(outputs.size(), 3U);
  EXPECT_EQ(outputs[0], g.find(kAnchorClassOutput));
  EXPECT_EQ(outputs[1], g.find(kAnchorBoxOutput));
  EXPECT_EQ(outputs[2], g.find(kAnchorDirectionOutput));
  EXPECT_EQ(g.find(kHeatmapOutput), -1);
  bool saw_class_bias = false;
  for (const nn::ParamSpec& p : g.frozen_params()) {
    if (p.name == std::string(kAnchorClassOutput) + ".weight") {
      EXPECT_EQ(p.shape, (std::vector<std::int64_t>{1, 1, c.backbone.head_channels, 6}));
    }
    if (p.name == std::string(kAnchorBoxOutput) + ".weight") {
      EXPECT_EQ(p.shape.back(), 6 * 7);
    }
    if (p.name == std::string(kAnchorDirectionOutput) + ".weight") {
      EXPECT_EQ(p.shape.back(), 6 * 2);
    }
    saw_class_bias = saw_class_bias || p.name == std::string(kAnchorClassOutput) + ".bias";
  }
  EXPECT_TRUE(saw_class_bias);
  EXPECT_FLOAT_EQ(g.nodes()[static_cast<std::size_t>(g.find(kAnchorClassOutput))].options.bias_init,
                  kAnchorPriorBias);
  // The centerpoint graph is untouched by the new family: same outputs as before.
  const nn::Graph centre = build_graph(testing::small_config());
  EXPECT_EQ(centre.outputs().size(), 2U);
  EXPECT_EQ(centre.find(kAnchorClassOutput), -1);
}

TEST(Anchors, SitOnCellCentresOnTheRoadWithTheClassSizes) {
  Config c = small_anchor_config();
  c.sensor.mount_height = 1.73F;
  const geometry::Box car = anchor_box(c, 2, 3, 0);
  EXPECT_FLOAT_EQ(car.x, c.grid.x_min + 3.5F * c.head_cell());
  EXPECT_FLOAT_EQ(car.y, c.grid.y_min + 2.5F * c.head_cell());
  EXPECT_NEAR(car.z, -1.73F + 0.78F, 1e-6F);  // KITTI: car centres about 0.95 m below the sensor
  EXPECT_FLOAT_EQ(car.l, 3.9F);
  EXPECT_FLOAT_EQ(car.yaw, 0.0F);
  const geometry::Box turned = anchor_box(c, 2, 3, 1);
  EXPECT_NEAR(turned.yaw, kHalfTurn / 2.0F, 1e-6F);
  const geometry::Box ped = anchor_box(c, 0, 0, 2);
  EXPECT_FLOAT_EQ(ped.l, 0.8F);
  EXPECT_NEAR(ped.z, -1.73F + 0.865F, 1e-6F);
  const geometry::Box cyc = anchor_box(c, 0, 0, 5);
  EXPECT_FLOAT_EQ(cyc.l, 1.76F);
  c.sensor.mount_height = 2.0F;  // a higher sensor: the road and the anchors move down
  EXPECT_NEAR(anchor_box(c, 2, 3, 0).z, -2.0F + 0.78F, 1e-6F);
}

TEST(Anchors, ResidualsRoundTripForEveryClassAndRotation) {
  const Config c = small_anchor_config();
  for (std::int32_t a = 0; a < kAnchorsPerCell; ++a) {
    const geometry::Box anchor = anchor_box(c, 4, 5, a);
    for (const float dyaw : {-0.7F, 0.0F, 0.4F, 1.2F}) {
      const geometry::Box box{.x = anchor.x + 0.3F,
                              .y = anchor.y - 0.45F,
                              .z = anchor.z + 0.1F,
                              .l = anchor.l * 1.2F,
                              .w = anchor.w * 0.9F,
                              .h = anchor.h * 1.05F,
                              .yaw = geometry::normalize_yaw(anchor.yaw + dyaw)};
      const AnchorResiduals r = encode_residuals(anchor, box);
      const float diagonal = std::sqrt(anchor.l * anchor.l + anchor.w * anchor.w);
      EXPECT_NEAR(r[0], 0.3F / diagonal, 1e-6F);
      EXPECT_NEAR(r[5], std::log(1.05F), 1e-6F);
      const geometry::Box back = decode_residuals(anchor, r);
      EXPECT_NEAR(back.x, box.x, 1e-5F) << a;
      EXPECT_NEAR(back.y, box.y, 1e-5F);
      EXPECT_NEAR(back.z, box.z, 1e-5F);
      EXPECT_NEAR(back.l, box.l, 1e-5F);
      EXPECT_NEAR(back.w, box.w, 1e-5F);
      EXPECT_NEAR(back.h, box.h, 1e-5F);
      EXPECT_NEAR(std::sin(back.yaw - box.yaw), 0.0F, 1e-5F);
      EXPECT_GT(std::cos(back.yaw - box.yaw), 0.0F);
    }
  }
}

struct AnchorMaps {
  explicit AnchorMaps(const Config& c)
      : config(c),
        h(c.head_height()),
        w(c.head_width()),
        cls(static_cast<std::size_t>(h * w * kAnchorsPerCell)),
        res(static_cast<std::size_t>(h * w * kAnchorsPerCell * kAnchorResiduals)),
        dir(static_cast<std::size_t>(h * w * kAnchorsPerCell * 2)) {
    std::fill(cls.span().begin(), cls.span().end(), -9.0F);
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
  // Anchor a at (row, col) scores p and regresses `box`; its direction bin says `bin`.
  void hit(int row, int col, int a, float p, const geometry::Box& box, int bin) {
    const std::ptrdiff_t flat = (row * w + col) * kAnchorsPerCell + a;
    cls[static_cast<std::size_t>(flat)] = std::log(p / (1.0F - p));
    const AnchorResiduals r = encode_residuals(anchor_box(config, row, col, a), box);
    std::copy(r.begin(), r.end(), res.data() + flat * kAnchorResiduals);
    dir[static_cast<std::size_t>(flat * 2 + bin)] = 2.0F;
    dir[static_cast<std::size_t>(flat * 2 + 1 - bin)] = -2.0F;
  }
  DecodeResult run() {
    nn::ConstTensor ct;
    nn::ConstTensor rt;
    nn::ConstTensor dt;
    EXPECT_EQ(nn::make_view(std::as_const(cls).span(), {1, h, w, kAnchorsPerCell}, ct),
              nn::Status::ok);
    EXPECT_EQ(nn::make_view(std::as_const(res).span(), {1, h, w, kAnchorsPerCell * 7}, rt),
              nn::Status::ok);
    EXPECT_EQ(nn::make_view(std::as_const(dir).span(), {1, h, w, kAnchorsPerCell * 2}, dt),
              nn::Status::ok);
    out.assign(static_cast<std::size_t>(config.decode.post_max), Detection{});
    return decode_anchors(
        config, ct, rt, dt,
        {logits, classes, pixels, order, boxes, scores, nms_order, keep, footprints}, out);
  }
  Config config;
  std::ptrdiff_t h;
  std::ptrdiff_t w;
  nn::AlignedBuffer cls;
  nn::AlignedBuffer res;
  nn::AlignedBuffer dir;
  std::vector<float> logits;
  std::vector<std::int32_t> classes, pixels, order, nms_order, keep;
  std::vector<geometry::Box> boxes;
  std::vector<float> scores;
  std::vector<geometry::BevFootprint> footprints;
  std::vector<Detection> out;
};

geometry::Box near_anchor(const Config& c, int row, int col, int a, float dyaw) {
  geometry::Box b = anchor_box(c, row, col, a);
  b.x += 0.2F;
  b.y -= 0.1F;
  b.l *= 1.1F;
  b.yaw = geometry::normalize_yaw(b.yaw + dyaw);
  return b;
}

TEST(AnchorDecode, EncodedBoxesComeBackForEveryClassAndRotation) {
  for (std::int32_t a = 0; a < kAnchorsPerCell; ++a) {
    AnchorMaps m(small_anchor_config());
    const geometry::Box box = near_anchor(m.config, 6, 7, a, 0.3F);
    m.hit(6, 7, a, 0.8F, box, direction_bin(box.yaw));
    const DecodeResult r = m.run();
    ASSERT_EQ(r.status, nn::Status::ok);
    ASSERT_EQ(r.count, 1U) << a;
    const Detection& d = m.out[0];
    EXPECT_EQ(d.cls, anchor_class(a));
    EXPECT_NEAR(d.score, 0.8F, 1e-5F);
    EXPECT_NEAR(d.box.x, box.x, 1e-5F);
    EXPECT_NEAR(d.box.y, box.y, 1e-5F);
    EXPECT_NEAR(d.box.l, box.l, 1e-5F);
    EXPECT_NEAR(std::sin(d.box.yaw - box.yaw), 0.0F, 1e-5F);
    EXPECT_GT(std::cos(d.box.yaw - box.yaw), 0.0F) << "the direction bin keeps the heading";
  }
}

TEST(AnchorDecode, TheDirectionBinFlipsTheHeading) {
  for (const float dyaw : {-0.5F, 0.2F, 1.0F}) {
    AnchorMaps m(small_anchor_config());
    const geometry::Box box = near_anchor(m.config, 3, 3, 1, dyaw);
    m.hit(3, 3, 1, 0.9F, box, 1 - direction_bin(box.yaw));  // the other half turn
    ASSERT_EQ(m.run().count, 1U);
    EXPECT_NEAR(std::cos(m.out[0].box.yaw - box.yaw), -1.0F, 1e-5F) << dyaw;
    EXPECT_EQ(direction_bin(m.out[0].box.yaw), 1 - direction_bin(box.yaw));
  }
}

TEST(AnchorDecode, ThresholdAndNmsPerClass) {
  AnchorMaps m(small_anchor_config());
  m.config.decode.nms_iou = 0.1F;
  // Two car anchors of one car (neighbouring cells, both rotations): one survives.
  const geometry::Box car = near_anchor(m.config, 5, 5, 0, 0.0F);
  m.hit(5, 5, 0, 0.9F, car, direction_bin(car.yaw));
  geometry::Box car2 = car;
  car2.x += 0.3F;
  m.hit(5, 6, 1, 0.7F, car2, direction_bin(car2.yaw));
  ASSERT_GT(geometry::iou_bev(car, car2), 0.1F);
  // A cyclist on the same spot: another class, not suppressed by the car.
  geometry::Box cyc = car;
  cyc.l = 1.7F;
  cyc.w = 0.6F;
  m.hit(5, 5, 4, 0.6F, cyc, direction_bin(cyc.yaw));
  // Below the threshold: not a candidate.
  m.hit(10, 10, 2, 0.05F, near_anchor(m.config, 10, 10, 2, 0.0F), 0);
  const DecodeResult r = m.run();
  ASSERT_EQ(r.status, nn::Status::ok);
  EXPECT_EQ(r.candidates, 3U);
  ASSERT_EQ(r.count, 2U);
  EXPECT_EQ(m.out[0].cls, 0);
  EXPECT_NEAR(m.out[0].score, 0.9F, 1e-5F);
  EXPECT_EQ(m.out[1].cls, 2);
}

TEST(AnchorDecode, KeepsTheBestPreMaxAndRefusesWrongShapes) {
  AnchorMaps m(small_anchor_config());  // pre_max 8, post_max 4
  for (int i = 0; i < 12; ++i) {        // far apart pedestrians: nothing suppresses them
    const int row = 1 + (i / 4) * 5;
    const int col = 1 + (i % 4) * 5;
    m.hit(row, col, 2, 0.2F + 0.05F * static_cast<float>(i),
          near_anchor(m.config, row, col, 2, 0.0F), 0);
  }
  const DecodeResult r = m.run();
  EXPECT_EQ(r.candidates, 12U);
  ASSERT_EQ(r.count, 4U);
  EXPECT_NEAR(m.out[0].score, 0.75F, 1e-5F);
  EXPECT_NEAR(m.out[3].score, 0.6F, 1e-5F);

  nn::ConstTensor wrong;
  ASSERT_EQ(nn::make_view(std::as_const(m.cls).span().first(static_cast<std::size_t>(m.h * m.w)),
                          {1, m.h, m.w, 1}, wrong),
            nn::Status::ok);
  EXPECT_EQ(decode_anchors(m.config, wrong, wrong, wrong, {}, m.out).status,
            nn::Status::shape_mismatch);
}

}  // namespace
}  // namespace mixsup::detectors
