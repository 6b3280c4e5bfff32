#pragma once
// The forward registrations of src/ops/, one per file; registry.cpp puts them in OpKind order.

#include "mixsup/nn/op.hpp"

namespace mixsup::nn::ops {

extern const OpDef kInput;
extern const OpDef kLinear;
extern const OpDef kConv2d;
extern const OpDef kConvTranspose2d;
extern const OpDef kRelu;
extern const OpDef kSigmoid;
extern const OpDef kConcat;
extern const OpDef kPillarMax;
extern const OpDef kScatterToBev;

}  // namespace mixsup::nn::ops
