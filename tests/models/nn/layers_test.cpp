// Per-row layers, pillar layers and tensor views against direct double computations.

#include "mixsup/nn/layers.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "mixsup/nn/pillars.hpp"

#include "nn_reference.hpp"

namespace mixsup::nn {
namespace {

using testing::Rng;

constexpr double kLayerTolerance = 1e-4;

TEST(TensorViewTest, ChecksShapeSizeAndAlignment) {
  AlignedBuffer b(64);
  Tensor t;
  EXPECT_EQ(make_view(b.span(), {1, 4, 4, 4}, t), Status::ok);
  EXPECT_EQ(t.rows(), 16);
  EXPECT_EQ(t.size(), 64U);
  EXPECT_EQ(make_view(b.span(), {1, 4, 4, 5}, t), Status::buffer_too_small);
  EXPECT_EQ(make_view(b.span().subspan(1), {1, 1, 1, 4}, t), Status::misaligned);
  EXPECT_EQ(make_view(b.span(), {1, -1, 1, 4}, t), Status::invalid_argument);
  EXPECT_EQ(t.shape(), (Shape{1, 4, 4, 4}));  // failed calls leave the view as it was
  // Sub-buffers laid out with aligned_floats() stay aligned.
  EXPECT_EQ(make_view(b.span().subspan(aligned_floats(5)), Shape::matrix(3, 5), t), Status::ok);
  ConstTensor ct = t;  // a writable view converts to a read-only one
  EXPECT_EQ(ct.data(), t.data());
  // An empty tensor (a frame without pillars) is a valid view.
  EXPECT_EQ(make_view(std::span<float>{}, Shape::matrix(0, 64), t), Status::ok);
}

TEST(LinearTest, MatchesReferenceAcrossRowBlocks) {
  struct LinearCase {
    std::ptrdiff_t rows, in_c, out_c;
    bool bias;
    Activation activation;
  };
  const std::array<LinearCase, 4> cases{{{37, 9, 64, true, Activation::none},
                                         {37, 64, 5, false, Activation::relu},
                                         {5001, 10, 3, true, Activation::relu},  // 3 row blocks
                                         {1, 3, 1, true, Activation::none}}};
  std::uint32_t seed = 100;
  for (const LinearCase& c : cases) {
    SCOPED_TRACE(c.rows);
    Rng rng(seed++);
    const Shape in_shape = Shape::matrix(c.rows, c.in_c);
    const LayerPlan plan = plan_linear(in_shape, c.out_c);
    ASSERT_EQ(plan.status, Status::ok);
    const AlignedBuffer x = testing::random_buffer(in_shape.size(), rng);
    const AlignedBuffer w = testing::random_buffer(static_cast<std::size_t>(c.in_c * c.out_c), rng);
    const AlignedBuffer b =
        testing::random_buffer(c.bias ? static_cast<std::size_t>(c.out_c) : 0, rng);
    AlignedBuffer y(plan.output.size());
    AlignedBuffer scratch(plan.scratch_floats);
    ASSERT_EQ(linear(testing::cview(x, in_shape), {w.span(), b.span()},
                     testing::view(y, plan.output), scratch.span(), c.activation),
              Status::ok);
    std::vector<double> want(y.size());
    for (std::ptrdiff_t r = 0; r < c.rows; ++r) {
      for (std::ptrdiff_t o = 0; o < c.out_c; ++o) {
        double acc = c.bias ? b[static_cast<std::size_t>(o)] : 0.0;
        for (std::ptrdiff_t i = 0; i < c.in_c; ++i) {
          acc += static_cast<double>(x[static_cast<std::size_t>(r * c.in_c + i)]) *
                 w[static_cast<std::size_t>(i * c.out_c + o)];
        }
        want[static_cast<std::size_t>(r * c.out_c + o)] =
            c.activation == Activation::relu ? std::max(acc, 0.0) : acc;
      }
    }
    EXPECT_LT(testing::relative_error(y.span(), want), kLayerTolerance);
  }
}

struct BnData {
  Shape shape;
  AlignedBuffer x, gamma, beta;
};

BnData bn_data(Shape shape, double offset, std::uint32_t seed) {
  Rng rng(seed);
  const auto c = static_cast<std::size_t>(shape.c);
  BnData d{shape, testing::random_buffer(shape.size(), rng, offset - 2.0, offset + 2.0),
           testing::random_buffer(c, rng, 0.5, 1.5), testing::random_buffer(c, rng)};
  return d;
}

void check_batch_norm_train(const BnData& d, float eps, bool in_place) {
  const auto c = static_cast<std::size_t>(d.shape.c);
  const auto rows = static_cast<std::size_t>(d.shape.rows());
  std::vector<double> mean(c, 0.0);
  std::vector<double> var(c, 0.0);
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t j = 0; j < c; ++j) {
      mean[j] += d.x[r * c + j];
    }
  }
  for (double& m : mean) {
    m /= static_cast<double>(rows);
  }
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t j = 0; j < c; ++j) {
      var[j] += (d.x[r * c + j] - mean[j]) * (d.x[r * c + j] - mean[j]);
    }
  }
  for (double& v : var) {
    v /= static_cast<double>(rows);
  }
  std::vector<double> want(d.x.size());
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t j = 0; j < c; ++j) {
      want[r * c + j] =
          (d.x[r * c + j] - mean[j]) / std::sqrt(var[j] + eps) * d.gamma[j] + d.beta[j];
    }
  }
  AlignedBuffer x_copy(d.x.size());
  std::copy(d.x.data(), d.x.data() + d.x.size(), x_copy.data());
  AlignedBuffer y(d.x.size());
  AlignedBuffer& out = in_place ? x_copy : y;
  std::vector<float> got_mean(c);
  std::vector<float> got_var(c);
  ASSERT_EQ(batch_norm_train(testing::cview(x_copy, d.shape), d.gamma.span(), d.beta.span(), eps,
                             testing::view(out, d.shape), {got_mean, got_var}),
            Status::ok);
  EXPECT_LT(testing::relative_error(out.span(), want), kLayerTolerance);
  EXPECT_LT(testing::relative_error(got_mean, mean), 1e-6);
  EXPECT_LT(testing::relative_error(got_var, var), 1e-6);
}

TEST(BatchNormTest, TrainingFormMatchesBatchStatistics) {
  check_batch_norm_train(bn_data({2, 7, 5, 3}, 0.0, 200), 1e-3F, false);
  check_batch_norm_train(bn_data(Shape::matrix(301, 64), 0.5, 201), 1e-5F, true);
  check_batch_norm_train(bn_data(Shape::matrix(40, 300), -1.0, 202), 1e-3F, false);  // 2 chunks
  // A mean far from zero: E[x^2] - E[x]^2 in float would lose the variance entirely.
  check_batch_norm_train(bn_data(Shape::matrix(500, 5), 3000.0, 203), 1e-3F, false);
}

TEST(BatchNormTest, FoldedInferenceEqualsTrainingFormWithTheSameStatistics) {
  const BnData d = bn_data({1, 9, 11, 64}, 0.3, 210);
  const auto c = static_cast<std::size_t>(d.shape.c);
  AlignedBuffer train(d.x.size());
  std::vector<float> mean(c);
  std::vector<float> var(c);
  const float eps = 1e-3F;
  ASSERT_EQ(batch_norm_train(testing::cview(d.x, d.shape), d.gamma.span(), d.beta.span(), eps,
                             testing::view(train, d.shape), {mean, var}),
            Status::ok);
  std::vector<float> scale(c);
  std::vector<float> shift(c);
  ASSERT_EQ(fold_batch_norm(d.gamma.span(), d.beta.span(), mean, var, eps, scale, shift),
            Status::ok);
  AlignedBuffer folded(d.x.size());
  ASSERT_EQ(batch_norm_inference(testing::cview(d.x, d.shape), scale, shift,
                                 testing::view(folded, d.shape), Activation::relu),
            Status::ok);
  double worst = 0.0;
  for (std::size_t i = 0; i < d.x.size(); ++i) {
    worst = std::max(worst, std::abs(static_cast<double>(folded[i]) -
                                     std::max(0.0, static_cast<double>(train[i]))));
  }
  EXPECT_LT(worst, 1e-5);
  EXPECT_EQ(fold_batch_norm(d.gamma.span(), d.beta.span(), mean, var, 0.0F, scale, shift),
            Status::invalid_argument);
  var[3] = -1.0F;
  EXPECT_EQ(fold_batch_norm(d.gamma.span(), d.beta.span(), mean, var, eps, scale, shift),
            Status::invalid_argument);
}

TEST(BatchNormTest, RefusesBadArguments) {
  const BnData d = bn_data(Shape::matrix(4, 3), 0.0, 220);
  std::vector<float> mean(3);
  std::vector<float> var(3);
  AlignedBuffer y(d.x.size());
  const ConstTensor x = testing::cview(d.x, d.shape);
  EXPECT_EQ(batch_norm_train(x, d.gamma.span(), d.beta.span(), 0.0F, testing::view(y, d.shape),
                             {mean, var}),
            Status::invalid_argument);
  EXPECT_EQ(batch_norm_train(x, d.gamma.span().first(2), d.beta.span(), 1e-3F,
                             testing::view(y, d.shape), {mean, var}),
            Status::shape_mismatch);
  AlignedBuffer empty;
  EXPECT_EQ(
      batch_norm_train(testing::cview(empty, Shape::matrix(0, 3)), d.gamma.span(), d.beta.span(),
                       1e-3F, testing::view(empty, Shape::matrix(0, 3)), {mean, var}),
      Status::invalid_argument);
}

TEST(ActivationTest, ReluAndSigmoidMatchTheirDefinitions) {
  Rng rng(300);
  const Shape s{1, 5, 7, 3};
  AlignedBuffer x = testing::random_buffer(s.size(), rng, -30.0, 30.0);
  x[0] = 100.0F;  // saturates without overflow
  x[1] = -100.0F;
  x[2] = 0.0F;
  AlignedBuffer y(s.size());
  ASSERT_EQ(sigmoid(testing::cview(x, s), testing::view(y, s)), Status::ok);
  std::vector<double> want(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    want[i] = 1.0 / (1.0 + std::exp(-static_cast<double>(x[i])));
  }
  EXPECT_LT(testing::relative_error(y.span(), want), 1e-6);
  EXPECT_FLOAT_EQ(y[0], 1.0F);  // within 4 ulps: NEON does not saturate to exactly 1
  EXPECT_GE(y[1], 0.0F);
  EXPECT_LT(y[1], 1e-30F);
  EXPECT_FLOAT_EQ(y[2], 0.5F);
  const std::vector<float> before(x.data(), x.data() + x.size());
  ASSERT_EQ(relu(testing::cview(x, s), testing::view(x, s)), Status::ok);  // in place
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_EQ(x[i], std::max(0.0F, before[i])) << i;
  }
  EXPECT_EQ(relu(testing::cview(x, s), testing::view(y, {1, 5, 7, 2})), Status::shape_mismatch);
}

TEST(ConcatTest, StacksChannelsInOrder) {
  Rng rng(400);
  const std::array<Shape, 3> shapes{{{2, 3, 5, 3}, {2, 3, 5, 5}, {2, 3, 5, 64}}};
  std::vector<AlignedBuffer> bufs;
  std::array<ConstTensor, 3> views;
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    bufs.push_back(testing::random_buffer(shapes[i].size(), rng));
  }
  for (std::size_t i = 0; i < shapes.size(); ++i) {
    views[i] = testing::cview(bufs[i], shapes[i]);
  }
  const LayerPlan plan = plan_concat_channels(shapes);
  ASSERT_EQ(plan.status, Status::ok);
  ASSERT_EQ(plan.output, (Shape{2, 3, 5, 72}));
  AlignedBuffer out(plan.output.size());
  ASSERT_EQ(concat_channels(views, testing::view(out, plan.output)), Status::ok);
  for (std::ptrdiff_t r = 0; r < plan.output.rows(); ++r) {
    std::ptrdiff_t c0 = 0;
    for (std::size_t i = 0; i < shapes.size(); ++i) {
      for (std::ptrdiff_t j = 0; j < shapes[i].c; ++j) {
        ASSERT_EQ(out[static_cast<std::size_t>(r * 72 + c0 + j)],
                  bufs[i][static_cast<std::size_t>(r * shapes[i].c + j)]);
      }
      c0 += shapes[i].c;
    }
  }
  const std::array<Shape, 2> mismatched{{{2, 3, 5, 3}, {2, 3, 4, 5}}};
  EXPECT_EQ(plan_concat_channels(mismatched).status, Status::shape_mismatch);
}

TEST(PillarMaxTest, MatchesPerPillarMaximumWithArgmax) {
  Rng rng(500);
  const std::ptrdiff_t points = 997;
  const std::ptrdiff_t pillars = 61;
  for (const std::ptrdiff_t c : {std::ptrdiff_t{3}, std::ptrdiff_t{5}, std::ptrdiff_t{64}}) {
    SCOPED_TRACE(c);
    const Shape fs = Shape::matrix(points, c);
    const AlignedBuffer f = testing::random_buffer(fs.size(), rng, -5.0, 5.0);
    std::vector<std::int32_t> pillar(static_cast<std::size_t>(points));
    for (auto& p : pillar) {
      // Pillars 0..49 get points, 50..60 stay empty; some points are dropped.
      p = rng.below(10) == 0 ? -1 : static_cast<std::int32_t>(rng.below(50));
    }
    std::vector<double> want(static_cast<std::size_t>(pillars * c),
                             -std::numeric_limits<double>::infinity());
    std::vector<std::int32_t> want_arg(want.size(), -1);
    for (std::ptrdiff_t i = 0; i < points; ++i) {
      const std::int32_t p = pillar[static_cast<std::size_t>(i)];
      for (std::ptrdiff_t j = 0; p >= 0 && j < c; ++j) {
        const auto o = static_cast<std::size_t>(p * c + j);
        const double v = f[static_cast<std::size_t>(i * c + j)];
        if (v > want[o]) {
          want[o] = v;
          want_arg[o] = static_cast<std::int32_t>(i);
        }
      }
    }
    for (double& v : want) {
      v = std::isinf(v) ? 0.0 : v;
    }
    const Shape os = Shape::matrix(pillars, c);
    AlignedBuffer out(os.size());
    AlignedBuffer out_fast(os.size());
    std::vector<std::int32_t> arg(os.size());
    ASSERT_EQ(pillar_max(testing::cview(f, fs), pillar, testing::view(out, os), arg), Status::ok);
    ASSERT_EQ(pillar_max(testing::cview(f, fs), pillar, testing::view(out_fast, os)), Status::ok);
    EXPECT_EQ(testing::relative_error(out.span(), want), 0.0);
    EXPECT_EQ(testing::relative_error(out_fast.span(), want), 0.0);
    EXPECT_EQ(arg, want_arg);
  }
}

TEST(PillarMaxTest, RefusesIndicesOutsideThePillars) {
  AlignedBuffer f(16);
  AlignedBuffer out(16);
  std::vector<std::int32_t> pillar{0, 1, 4, 2};
  const Shape fs = Shape::matrix(4, 4);
  const Shape os = Shape::matrix(4, 4);
  out[0] = 7.0F;
  EXPECT_EQ(pillar_max(testing::cview(f, fs), pillar, testing::view(out, os)),
            Status::index_out_of_range);
  EXPECT_EQ(out[0], 7.0F);  // nothing written
  pillar[2] = -2;
  EXPECT_EQ(pillar_max(testing::cview(f, fs), pillar, testing::view(out, os)),
            Status::index_out_of_range);
  EXPECT_EQ(pillar_max(testing::cview(f, fs), std::span(pillar).first(3), testing::view(out, os)),
            Status::shape_mismatch);
}

TEST(ScatterTest, WritesPillarsAtTheirCellsAndZeroesTheRest) {
  Rng rng(600);
  const std::ptrdiff_t c = 5;
  const Shape canvas_shape{2, 13, 11, c};
  std::vector<BevCoord> coords;
  std::vector<int> owner(canvas_shape.size() / static_cast<std::size_t>(c), -1);
  while (coords.size() < 70) {
    const BevCoord q{static_cast<std::int32_t>(rng.below(2)),
                     static_cast<std::int32_t>(rng.below(13)),
                     static_cast<std::int32_t>(rng.below(11))};
    const auto cell = static_cast<std::size_t>((q.batch * 13 + q.y) * 11 + q.x);
    if (owner[cell] < 0) {
      owner[cell] = static_cast<int>(coords.size());
      coords.push_back(q);
    }
  }
  const Shape fs = Shape::matrix(static_cast<std::ptrdiff_t>(coords.size()), c);
  const AlignedBuffer f = testing::random_buffer(fs.size(), rng);
  AlignedBuffer canvas = testing::random_buffer(canvas_shape.size(), rng);  // stale contents
  ASSERT_EQ(scatter_to_bev(testing::cview(f, fs), coords, testing::view(canvas, canvas_shape)),
            Status::ok);
  for (std::size_t cell = 0; cell < owner.size(); ++cell) {
    for (std::size_t j = 0; j < static_cast<std::size_t>(c); ++j) {
      const float want = owner[cell] < 0 ? 0.0F : f[static_cast<std::size_t>(owner[cell]) * 5 + j];
      ASSERT_EQ(canvas[cell * 5 + j], want) << cell;
    }
  }
  coords[10].x = 11;
  canvas[0] = 3.0F;
  EXPECT_EQ(scatter_to_bev(testing::cview(f, fs), coords, testing::view(canvas, canvas_shape)),
            Status::index_out_of_range);
  EXPECT_EQ(canvas[0], 3.0F);
  coords[10].x = 0;
  coords[11].batch = 2;
  EXPECT_EQ(scatter_to_bev(testing::cview(f, fs), coords, testing::view(canvas, canvas_shape)),
            Status::index_out_of_range);
}

}  // namespace
}  // namespace mixsup::nn
