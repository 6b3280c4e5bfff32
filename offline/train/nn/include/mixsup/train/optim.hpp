#pragma once
// Optimisers and what goes with them: Adam / AdamW, the one-cycle learning-rate schedule and
// global gradient-norm clipping. Parameters are caller-owned float spans with a gradient span
// of the same size (what the backward kernels accumulate into).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace mixsup::train {

struct ParamRef {
  std::span<float> value;
  std::span<const float> grad;
  bool decay = true;  // weight decay applies (usually false for biases and BN gamma/beta)
};

struct AdamConfig {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
  double weight_decay = 0.0;
  // true: AdamW (decoupled decay, p -= lr * wd * p before the Adam step);
  // false: classic Adam with L2 (wd * p added to the gradient, then scaled by the moments).
  bool decoupled = true;
};

// Adam (Kingma & Ba) with bias correction; moments in double so long runs do not drift with
// float rounding. State is per parameter, in the order given. The spans are kept: the
// parameter and gradient buffers must outlive the optimiser.
class Adam {
 public:
  // Throws TrainError for a value/grad size mismatch or a config out of range.
  Adam(std::vector<ParamRef> params, AdamConfig config);

  // One update with learning rate lr, from the gradients currently in the grad spans:
  //   t += 1; g' = g (+ wd p when !decoupled); m = b1 m + (1 - b1) g'; v = b2 v + (1 - b2) g'^2
  //   p -= lr * wd * p (when decoupled);  p -= lr * (m / (1 - b1^t)) / (sqrt(v / (1 - b2^t)) + eps)
  void step(double lr);

  [[nodiscard]] std::int64_t steps() const noexcept { return steps_; }
  [[nodiscard]] const AdamConfig& config() const noexcept { return config_; }
  // Moments of parameter i (for checkpoints and tests).
  [[nodiscard]] std::span<const double> first_moment(std::size_t i) const { return m_.at(i); }
  [[nodiscard]] std::span<const double> second_moment(std::size_t i) const { return v_.at(i); }
  [[nodiscard]] std::size_t size() const noexcept { return params_.size(); }
  // Puts back the state of a checkpoint (step count and both moments of every parameter, in
  // the order given to the constructor), so training resumes with the same numbers. Throws
  // TrainError for a negative step or a moment count or size that does not match.
  void restore(std::int64_t steps, std::vector<std::vector<double>> first,
               std::vector<std::vector<double>> second);

 private:
  std::vector<ParamRef> params_;
  AdamConfig config_;
  std::vector<std::vector<double>> m_;
  std::vector<std::vector<double>> v_;
  std::int64_t steps_ = 0;
};

// One-cycle schedule (Smith & Topin; the form PyTorch's OneCycleLR uses with cosine annealing).
// With T = total_steps, W = pct_start * (T - 1), lr0 = max_lr / div_factor and
// lr_end = lr0 / final_div_factor, step t in [0, T - 1] gets
//   t <= W:  lr = lr0 + (max_lr - lr0) * (1 - cos(pi * t / W)) / 2            (warm-up)
//   t >  W:  lr = max_lr + (lr_end - max_lr) * (1 - cos(pi * (t - W) / (T - 1 - W))) / 2
// so lr(0) = lr0, lr(W) = max_lr (the peak), lr(T - 1) = lr_end; steps past T - 1 stay at lr_end.
struct OneCycleConfig {
  std::int64_t total_steps = 0;
  double max_lr = 1e-3;
  double pct_start = 0.4;
  double div_factor = 10.0;
  double final_div_factor = 1e4;
};

class OneCycle {
 public:
  // Throws TrainError unless total_steps >= 2, max_lr > 0, 0 < pct_start < 1, factors >= 1.
  explicit OneCycle(OneCycleConfig config);
  [[nodiscard]] double lr(std::int64_t step) const noexcept;
  [[nodiscard]] double warmup_end() const noexcept { return warmup_end_; }
  [[nodiscard]] const OneCycleConfig& config() const noexcept { return config_; }

 private:
  OneCycleConfig config_;
  double warmup_end_ = 0.0;
};

// L2 norm of all gradients together (in double).
[[nodiscard]] double global_grad_norm(std::span<const std::span<const float>> grads) noexcept;

// If the global norm exceeds max_norm, scales every gradient by max_norm / norm so the norm
// becomes exactly max_norm (up to float rounding); otherwise leaves them. Returns the norm
// before clipping. Throws TrainError for max_norm <= 0.
double clip_grad_norm(std::span<const std::span<float>> grads, double max_norm);

}  // namespace mixsup::train
