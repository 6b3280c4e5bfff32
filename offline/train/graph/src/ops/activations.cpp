// Both differentiate through their forward's output (the mask, y (1 - y)).

#include "mixsup/train/backward.hpp"

#include "train_ops.hpp"

namespace mixsup::train::ops {

namespace {

void relu_back(const OpBackward& a) {
  relu_backward(a.output, a.grad, a.sink.target(0));
  a.sink.commit(0);
}

void sigmoid_back(const OpBackward& a) {
  sigmoid_backward(a.output, a.grad, a.sink.target(0));
  a.sink.commit(0);
}

}  // namespace

const TrainOpDef kRelu{nn::OpKind::relu, nullptr, relu_back, false};
const TrainOpDef kSigmoid{nn::OpKind::sigmoid, nullptr, sigmoid_back, false};

}  // namespace mixsup::train::ops
