#include <algorithm>
#include <array>

#include "mixsup/nn/op.hpp"
#include "mixsup/train/backward.hpp"

#include "train_ops.hpp"

namespace mixsup::train::ops {

namespace {

void backward(const OpBackward& a) {
  // Split into buffers of their own first: an input listed twice gets two parts, and its
  // second target is only handed out after the first was committed.
  std::array<nn::Tensor, nn::kMaxOpInputs> parts{};
  const std::size_t count = a.inputs.size();
  for (std::size_t k = 0; k < count; ++k) {
    parts[k] = a.sink.part(k);
  }
  concat_channels_backward(a.grad, std::span<const nn::Tensor>(parts.data(), count));
  for (std::size_t k = 0; k < count; ++k) {
    const nn::Tensor t = a.sink.target(k);
    if (t.data() != nullptr) {
      std::copy_n(parts[k].data(), t.size(), t.data());
      a.sink.commit(k);
    }
  }
}

}  // namespace

const TrainOpDef kConcat{nn::OpKind::concat, nullptr, backward, false};

}  // namespace mixsup::train::ops
