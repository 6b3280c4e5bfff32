#include "mixsup/train/backward.hpp"

#include "train_ops.hpp"

namespace mixsup::train::ops {

namespace {

// The gradient goes to the point that won each (pillar, channel), as the forward recorded.
void backward(const OpBackward& a) {
  pillar_max_backward(a.argmax, a.grad, a.sink.target(0));
  a.sink.commit(0);
}

}  // namespace

const TrainOpDef kPillarMax{nn::OpKind::pillar_max, nullptr, backward, true};

}  // namespace mixsup::train::ops
