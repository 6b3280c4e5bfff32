#include <array>
#include <string>

#include "mixsup/nn/op.hpp"
#include "mixsup/train/error.hpp"

#include "train_ops.hpp"

namespace mixsup::train::ops {

namespace {

// In OpKind order, like models/nn's table.
constexpr auto kOps = std::to_array<const TrainOpDef*>({
    &kInput,
    &kLinear,
    &kConv2d,
    &kConvTranspose2d,
    &kRelu,
    &kSigmoid,
    &kConcat,
    &kPillarMax,
    &kScatterToBev,
});
static_assert(kOps.size() == nn::kOpKindCount, "every OpKind needs exactly one entry in kOps");

}  // namespace

const TrainOpDef& train_op_def(nn::OpKind kind) noexcept {
  return *kOps[static_cast<std::size_t>(kind)];
}

void check_train_op_registry() {
  nn::check_op_registry();
  for (std::size_t i = 0; i < kOps.size(); ++i) {
    const TrainOpDef& d = *kOps[i];
    const std::string what = "train op registry: entry " + std::to_string(i);
    if (static_cast<std::size_t>(d.kind) != i) {
      throw TrainError(what + " registered at another kind's index");
    }
    const nn::OpDef& f = nn::op_def(d.kind);
    if (d.backward == nullptr && d.kind != nn::OpKind::input) {
      throw TrainError(what + " (" + f.name + ") has no backward");
    }
    if ((d.fan_in == nullptr) != (f.weight_shape == nullptr)) {
      throw TrainError(what + " (" + f.name + ") has a fan-in without weights or weights without");
    }
  }
}

}  // namespace mixsup::train::ops
