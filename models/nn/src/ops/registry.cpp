#include <array>
#include <stdexcept>
#include <string>

#include "mixsup/nn/op.hpp"

#include "ops.hpp"

namespace mixsup::nn {

namespace {

// In OpKind order. The definitions are constant-initialised in their own files, so the table
// holds no start-up order hazard.
constexpr auto kOps = std::to_array<const OpDef*>({
    &ops::kInput,
    &ops::kLinear,
    &ops::kConv2d,
    &ops::kConvTranspose2d,
    &ops::kRelu,
    &ops::kSigmoid,
    &ops::kConcat,
    &ops::kPillarMax,
    &ops::kScatterToBev,
});
static_assert(kOps.size() == kOpKindCount, "every OpKind needs exactly one entry in kOps");

}  // namespace

const OpDef& op_def(OpKind kind) noexcept {
  return *kOps[static_cast<std::size_t>(kind)];
}

void check_op_registry() {
  for (std::size_t i = 0; i < kOps.size(); ++i) {
    const OpDef& d = *kOps[i];
    const std::string what = "op registry: entry " + std::to_string(i);
    if (static_cast<std::size_t>(d.kind) != i) {
      throw std::logic_error(what + " (" + d.name + ") registered at another kind's index");
    }
    if (d.plan == nullptr || (d.forward == nullptr && d.kind != OpKind::input)) {
      throw std::logic_error(what + " (" + d.name + ") lacks its plan or forward");
    }
  }
}

}  // namespace mixsup::nn
