#include "train_ops.hpp"

namespace mixsup::train::ops {

// Graph inputs take no gradient.
const TrainOpDef kInput{nn::OpKind::input, nullptr, nullptr, false};

}  // namespace mixsup::train::ops
