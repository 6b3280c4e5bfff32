#include "mixsup/weights/fold.hpp"

#include <cmath>
#include <cstddef>
#include <span>
#include <string>

#include "mixsup/weights/error.hpp"

namespace mixsup::weights {

Error fold_batch_norm_into(std::span<float> weight, std::span<const float> bias_in,
                           const BatchNormParams& bn, std::span<float> bias_out) {
  const std::size_t c = bn.gamma.size();
  if (c == 0 || bn.beta.size() != c || bn.running_mean.size() != c || bn.running_var.size() != c) {
    return {ErrorCode::invalid_argument,
            "fold batch norm: gamma, beta, mean and var must have the same non-zero size"};
  }
  if (weight.size() % c != 0) {
    return {ErrorCode::invalid_argument, "fold batch norm: weight size " +
                                             std::to_string(weight.size()) +
                                             " is not a multiple of out_c " + std::to_string(c)};
  }
  if (bias_out.size() != c || (!bias_in.empty() && bias_in.size() != c)) {
    return {ErrorCode::invalid_argument, "fold batch norm: bias must have out_c entries"};
  }
  if (!(bn.epsilon > 0.0F)) {
    return {ErrorCode::invalid_argument, "fold batch norm: epsilon must be > 0"};
  }
  for (std::size_t o = 0; o < c; ++o) {
    if (!(bn.running_var[o] >= 0.0F)) {
      return {ErrorCode::invalid_argument,
              "fold batch norm: running var of channel " + std::to_string(o) + " is negative"};
    }
  }
  for (std::size_t o = 0; o < c; ++o) {
    const double s =
        static_cast<double>(bn.gamma[o]) /
        std::sqrt(static_cast<double>(bn.running_var[o]) + static_cast<double>(bn.epsilon));
    for (std::size_t i = o; i < weight.size(); i += c) {
      weight[i] = static_cast<float>(static_cast<double>(weight[i]) * s);
    }
    const double b = bias_in.empty() ? 0.0 : static_cast<double>(bias_in[o]);
    bias_out[o] = static_cast<float>((b - static_cast<double>(bn.running_mean[o])) * s +
                                     static_cast<double>(bn.beta[o]));
  }
  return {};
}

}  // namespace mixsup::weights
