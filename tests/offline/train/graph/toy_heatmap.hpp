#pragma once
// The toy task of the graph-trainer tests: from a map with 1 to 3 broad blobs, predict the
// sharper Gaussian heatmap at the same centres (a CenterPoint heatmap in miniature). Samples
// come from a caller-owned std::mt19937_64 (the "data loader"), so its state is part of what a
// checkpoint must carry; the loss is the per-pixel KL divergence of the sigmoid output from the
// soft target (binary cross-entropy minus the target's entropy): 0 for a perfect fit.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/nn/tensor.hpp"
#include "mixsup/train/graph_trainer.hpp"
#include "mixsup/train/init.hpp"

namespace mixsup::train::test {

inline constexpr std::ptrdiff_t kToySize = 16;

inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11U) * 0x1.0p-53;
}

inline nn::Graph toy_graph() {
  nn::Graph g;
  const int x = g.input("map", 1);
  const int a = g.conv2d("conv1", x, 8, 3, 1);
  const int b = g.conv2d("conv2", a, 8, 3, 1);
  nn::LayerOptions head;
  head.bias = true;
  head.batch_norm = false;
  head.activation = nn::Activation::none;
  head.bias_init = prior_bias(0.1);
  g.mark_output(g.conv2d("heatmap", b, 1, 1, 1, head));
  return g;
}

// `images` samples: input blobs (sigma 2.5) and target peaks (sigma 1), both {n, 16, 16, 1}.
struct ToyBatch {
  nn::AlignedBuffer input;
  nn::AlignedBuffer target;
  std::ptrdiff_t images = 0;

  ToyBatch(std::ptrdiff_t n, std::mt19937_64& rng)
      : input(static_cast<std::size_t>(n * kToySize * kToySize)),
        target(static_cast<std::size_t>(n * kToySize * kToySize)),
        images(n) {
    for (std::ptrdiff_t i = 0; i < n; ++i) {
      const int peaks = 1 + static_cast<int>(uniform01(rng) * 3.0);
      for (int p = 0; p < peaks; ++p) {
        const double cy = 2.0 + uniform01(rng) * (kToySize - 4);
        const double cx = 2.0 + uniform01(rng) * (kToySize - 4);
        for (std::ptrdiff_t y = 0; y < kToySize; ++y) {
          for (std::ptrdiff_t x = 0; x < kToySize; ++x) {
            const double d2 = (static_cast<double>(y) - cy) * (static_cast<double>(y) - cy) +
                              (static_cast<double>(x) - cx) * (static_cast<double>(x) - cx);
            const auto k = static_cast<std::size_t>((i * kToySize + y) * kToySize + x);
            input[k] = std::max(input[k], static_cast<float>(std::exp(-d2 / (2.0 * 6.25))));
            target[k] = std::max(target[k], static_cast<float>(std::exp(-d2 / 2.0)));
          }
        }
      }
    }
  }

  // Images [first, first + count) as a view.
  [[nodiscard]] nn::ConstTensor input_view(std::ptrdiff_t first, std::ptrdiff_t count) const {
    nn::ConstTensor t;
    const auto px = static_cast<std::size_t>(kToySize * kToySize);
    static_cast<void>(nn::make_view(input.span().subspan(static_cast<std::size_t>(first) * px),
                                    nn::Shape{count, kToySize, kToySize, 1}, t));
    return t;
  }
};

// Splits a batch into equal replica parts and returns the step's inputs; `views` must outlive
// them (one ConstTensor per replica).
inline std::vector<nn::GraphInputs> split(const ToyBatch& batch, int replicas,
                                          std::vector<nn::ConstTensor>& views) {
  const std::ptrdiff_t per = batch.images / replicas;
  views.clear();
  for (int r = 0; r < replicas; ++r) {
    views.push_back(batch.input_view(r * per, per));
  }
  std::vector<nn::GraphInputs> in;
  for (int r = 0; r < replicas; ++r) {
    in.push_back(
        {std::span<const nn::ConstTensor>(&views[static_cast<std::size_t>(r)], 1), {}, {}, 0, 1});
  }
  return in;
}

// KL loss of replica r's part, averaged over the whole batch's pixels.
inline ReplicaLoss toy_loss(const ToyBatch& batch, int replicas) {
  return [&batch, replicas](int r, std::span<const nn::ConstTensor> outputs,
                            std::span<const nn::Tensor> grads) {
    const nn::ConstTensor z = outputs[0];
    const std::size_t per = z.size();
    const double total = static_cast<double>(per) * replicas;
    const float* t = batch.target.data() + static_cast<std::size_t>(r) * per;
    double loss = 0.0;
    for (std::size_t k = 0; k < per; ++k) {
      const double logit = z.data()[k];
      const double target = t[k];
      const double p = 1.0 / (1.0 + std::exp(-logit));
      // BCE with logits, stable: max(z, 0) - z t + log(1 + exp(-|z|)).
      const double bce =
          std::max(logit, 0.0) - logit * target + std::log1p(std::exp(-std::abs(logit)));
      const double entropy = (target > 0.0 ? -target * std::log(target) : 0.0) +
                             (target < 1.0 ? -(1.0 - target) * std::log(1.0 - target) : 0.0);
      loss += (bce - entropy) / total;
      grads[0].data()[k] = static_cast<float>((p - target) / total);
    }
    return loss;
  };
}

}  // namespace mixsup::train::test
