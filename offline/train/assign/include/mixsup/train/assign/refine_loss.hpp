#pragma once
// The second stage's losses with the paper's normalisers (docs/method.md section 4):
// L = (1 / |Sa u Sc u Sn|) sum BCE(score) + (1 / |Sa|) sum smooth-L1(residuals), the first over
// every sampled proposal, the second over the box-matched ones (anchor_box_loss, SECOND's
// smooth L1 with the yaw as a sine difference, on the proposal's residual map [proposals, 7]).
#include <span>

namespace mixsup::train {

// Binary cross-entropy of each logit against its soft target t in [0, 1]:
// softplus(x) - t x (from the logit, exact for large |x|), summed and divided by
// max(1, normaliser). grad (same size, or empty) is overwritten with d loss / d x =
// (sigmoid(x) - t) / n. Throws AssignError when the sizes differ.
[[nodiscard]] double soft_score_loss(std::span<const float> logits, std::span<const float> targets,
                                     double normaliser, std::span<float> grad);

}  // namespace mixsup::train
