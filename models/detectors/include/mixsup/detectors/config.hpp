#pragma once
// The pillar detectors' configuration (centerpoint-pillar, anchor-pillar): everything the network,
// its pre-processing (pillarisation) and its post-processing (decoding, NMS) need. The
// frozen-weights file stores it (io/model writes it as JSON), so a runtime rebuilds exactly the
// trained network.
//
// Why these defaults: on this 2-core host the default forward must take <= 25 ms on one core
// (issue 5), and a 3x3 convolution costs 18 * c_in * c_out FLOP per output pixel. At the
// ~90-100 GFLOP/s the convolutions reach with -march=native (bench/conv_bench) that leaves about
// 1.5-2 GFLOP. So: the camera's half-space only (x in [0, 51.2) m, y in [-25.6, 25.6) m, where
// KITTI-style evaluation scores objects), 0.32 m pillars (a 160 x 160 canvas), the first block
// already at stride 2, and the head at stride 2 (0.64 m cells, the resolution of CenterPoint's
// nuScenes pillar model at 0.8 m). bench/detector_bench measures the result.

#include <array>
#include <cstdint>
#include <string_view>

namespace mixsup::detectors {

inline constexpr std::string_view kCenterPointPillar = "centerpoint-pillar";
inline constexpr std::string_view kAnchorPillar = "anchor-pillar";
// Either first stage with the second (refinement) stage of Config::refine: the names the weights
// header and `mixsup train --architecture` use for the two-stage models.
inline constexpr std::string_view kCenterPointTwoStage = "centerpoint-two-stage";
inline constexpr std::string_view kAnchorTwoStage = "anchor-two-stage";

// Both families share the pillar encoder and the backbone; they differ in the head, its
// decoding and the training assignment. A config without the field is centerpoint-pillar, so
// every file written before anchor-pillar existed keeps its meaning.
enum class Architecture : std::uint8_t { centerpoint_pillar, anchor_pillar };
[[nodiscard]] std::string_view architecture_name(Architecture a) noexcept;
inline constexpr int kNumClasses = 3;  // io::ObjectClass order: car, pedestrian, cyclist
inline constexpr int kPointFeatures =
    9;  // x y z i, offsets to pillar mean (3), to pillar centre (2)
inline constexpr int kRegressionChannels = 8;  // dx dy z log l, w, h sin cos

// Length, width, height in metres.
using BoxSize = std::array<float, 3>;
using SizePrior = std::array<BoxSize, kNumClasses>;
// PointPillars' KITTI anchor sizes (car, pedestrian, cyclist). The synthetic world's training
// split has geometric-mean sizes within 8 % of these.
inline constexpr SizePrior kKittiSizePrior = {
    {{3.9F, 1.6F, 1.56F}, {0.8F, 0.6F, 1.73F}, {1.76F, 0.6F, 1.73F}}};
// Plain CenterPoint: the size channels are log(l, w, h) themselves. Weights files written before
// the prior existed carry no prior and mean this.
inline constexpr SizePrior kUnitSizePrior = {
    {{1.0F, 1.0F, 1.0F}, {1.0F, 1.0F, 1.0F}, {1.0F, 1.0F, 1.0F}}};

// The point-cloud region and its pillar grid. Rows of the canvas index y, columns index x.
struct PillarGrid {
  float x_min = 0.0F;
  float x_max = 51.2F;
  float y_min = -25.6F;
  float y_max = 25.6F;
  float z_min = -3.0F;
  float z_max = 1.0F;
  float pillar = 0.32F;  // metres, square pillars

  [[nodiscard]] int width() const noexcept;   // columns (x)
  [[nodiscard]] int height() const noexcept;  // rows (y)
};

// What each point tells the pillar network (pillarize.hpp). PointPillars' decoration starts with
// the point's x and y in the sensor frame: a model then knows where in the grid it looks, which
// also ties it to the grid it was trained on. Without them (absolute_xy false; the two features
// are written as 0) the network is translation-equivariant in BEV, so weights trained on the front
// grid with rotations of the whole scene run on any grid, e.g. the full circle.
struct PointFeatures {
  bool absolute_xy = true;
};

struct Capacity {
  std::int32_t max_points = 150'000;  // per frame; more are truncated and counted
  std::int32_t max_pillars = 16'000;  // non-empty pillars; points of further pillars dropped
};

struct Backbone {
  int pfn_channels = 32;
  // Three blocks, each a stride-2 3x3 convolution then `convs` stride-1 3x3 convolutions.
  std::array<int, 3> channels = {32, 64, 128};
  std::array<int, 3> convs = {1, 2, 2};
  // Each block's output is brought to the head's stride (that of block 0) by a transposed
  // convolution (stride 1, 2, 4: stride 1 is a 1x1 convolution) with this many channels.
  int up_channels = 32;
  int head_channels = 48;  // the shared 3x3 convolution before the two output convolutions
  // 0: the box regression reads the shared convolution too. Otherwise the regression output
  // gets a 3x3 convolution of its own, of this width, so geometry need not share features
  // with the heatmap.
  int box_head_channels = 0;
  // 0: yaw from (sin, cos) alone, whose sign the points may not tell. 2: a direction output of
  // two logits beside the regression (SECOND's direction classifier): which half-turn the
  // heading lies in, from box labels only; decode turns the regressed yaw into that half.
  int direction_bins = 0;
  // Training only: the running statistics' update rate (CenterPoint's 0.01). A short run needs
  // more, or its eval-form batch norm still remembers the initial statistics.
  float bn_momentum = 0.01F;
};

enum class NmsKind : std::uint8_t { circle, rotated };

struct Decode {
  float score_threshold = 0.1F;
  int pre_max = 500;   // candidates (local heatmap maxima above the threshold) kept by score
  int post_max = 100;  // detections per frame
  NmsKind nms = NmsKind::rotated;
  float nms_iou = 0.1F;  // rotated: suppress above this BEV IoU (same class)
  // circle: CenterPoint's per-class centre distances in metres (its "min_radius" are squared).
  std::array<float, kNumClasses> circle_radius = {2.0F, 0.5F, 0.8F};
  // The size channels are log(size / prior of the detected class): the regression is shared
  // by all classes, and with a prior its zero output is a plausible box of each class rather
  // than one size for all (cyclists came out 0.19 m short with shared log sizes). The targets
  // are still docs/method.md's log(l, w, h) (section 3), shifted by a per-class constant.
  SizePrior size_prior = kKittiSizePrior;
};

// The frame the model's points are in: the sensor's, x forward, y left, z up (right-handed),
// origin at the sensor, which sat mount_height metres above a level road (KITTI's Velodyne:
// 1.73). The node moves points from a vehicle frame (ground at z = 0) into this frame by
// z - mount_height, and the boxes back by + mount_height (runtime/node/README.md, "Frames").
struct SensorFrame {
  float mount_height = 1.73F;
};

// anchor-pillar's anchors (SECOND on KITTI): per head cell, per class, two rotations, so
// kAnchorsPerCell anchors ordered class-major (anchor a: class a / 2, rotation a % 2). Their sizes
// are decode.size_prior, PointPillars' KITTI anchor sizes (car 3.9 x 1.6 x 1.56, pedestrian
// 0.8 x 0.6 x 1.73, cyclist 1.76 x 0.6 x 1.73). KITTI's anchors sit at z = -1.78 (car) in the
// Velodyne frame, an object standing on a road 1.73 m below the sensor; this project's frame has
// the road at z = -sensor.mount_height too (SensorFrame), so an anchor's centre is
// -mount_height + h / 2: the class's box resting on the road, wherever the sensor is mounted.
inline constexpr int kAnchorRotations = 2;  // yaw 0 and pi / 2
inline constexpr int kAnchorsPerCell = kNumClasses * kAnchorRotations;
inline constexpr int kAnchorResiduals = 7;  // SECOND's encoding, see decode.hpp
// SECOND's box-label IoU thresholds per class (KITTI): matched at or above, unmatched below,
// between ignored. Training constants: they do not change the network, so they are not stored
// with the weights.
inline constexpr std::array<float, kNumClasses> kAnchorMatched = {0.6F, 0.5F, 0.5F};
inline constexpr std::array<float, kNumClasses> kAnchorUnmatched = {0.45F, 0.35F, 0.35F};
// MixSup's box-cluster IoU thresholds (docs/method.md section 4): positive at or above, ignored
// from the second up to the first, no say below the second.
inline constexpr std::array<float, kNumClasses> kClusterPositive = {0.8F, 0.6F, 0.6F};
inline constexpr std::array<float, kNumClasses> kClusterNegative = {0.1F, 0.15F, 0.15F};

// The second stage (refine.hpp): the best `proposals` first-stage detections, each pooled from
// the BEV feature map (a grid x grid lattice of bilinear samples over the box) and from up to
// max_points of the frame's points inside it (a point encoder of point_channels, max-pooled),
// then two hidden layers of `hidden` and a confidence logit and 7 residuals per proposal.
// Pooling reads the box scaled by region_scale, so a proposal a little short still sees its
// object's ends.
struct Refine {
  bool enabled = false;
  int proposals = 100;  // K: the runtime's buffers are sized by it
  int grid = 5;
  int max_points = 32;  // per proposal; more are subsampled evenly in point order
  int point_channels = 32;
  int hidden = 128;
  float region_scale = 1.2F;
};
// Proposals are matched to box labels (box regression) above this 3D IoU and score targets ramp
// from 0 at the first IoU to 1 at the second (docs/method.md section 4). Training constants.
inline constexpr float kRefineRegressionIou = 0.55F;
inline constexpr float kRefineSoftLow = 0.25F;
inline constexpr float kRefineSoftHigh = 0.75F;

struct Config {
  Architecture architecture = Architecture::centerpoint_pillar;
  Refine refine{};
  PillarGrid grid{};
  PointFeatures point_features{};
  SensorFrame sensor{};
  Capacity capacity{};
  Backbone backbone{};
  Decode decode{};

  // The head's map: stride 2 of the canvas.
  [[nodiscard]] int head_stride() const noexcept { return 2; }
  [[nodiscard]] int head_width() const noexcept;
  [[nodiscard]] int head_height() const noexcept;
  [[nodiscard]] float head_cell() const noexcept { return grid.pillar * 2.0F; }
};

// The name of the whole model: the first stage's architecture_name, or the two-stage name when
// refine.enabled.
[[nodiscard]] std::string_view model_name(const Config& config) noexcept;

// Empty when valid, otherwise what is wrong ("grid: x_max must exceed x_min"). Checked by
// build_graph and by io/model when a file's config is read.
[[nodiscard]] std::string_view validate(const Config& config) noexcept;

}  // namespace mixsup::detectors
