#include "mixsup/train/assign/refine_loss.hpp"

#include <algorithm>

#include "loss_math.hpp"

namespace mixsup::train {

double soft_score_loss(std::span<const float> logits, std::span<const float> targets,
                       double normaliser, std::span<float> grad) {
  loss_math::check_size(targets.size(), logits.size(), "soft_score_loss: targets");
  if (!grad.empty()) {
    loss_math::check_size(grad.size(), logits.size(), "soft_score_loss: grad");
  }
  const double inv_n = 1.0 / std::max(1.0, normaliser);
  double sum = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const double x = logits[i];
    const double t = targets[i];
    sum += loss_math::softplus(x) - t * x;
    if (!grad.empty()) {
      grad[i] = static_cast<float>((loss_math::sigmoid(x) - t) * inv_n);
    }
  }
  return sum * inv_n;
}

}  // namespace mixsup::train
