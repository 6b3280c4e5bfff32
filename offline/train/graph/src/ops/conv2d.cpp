#include "mixsup/train/backward.hpp"
#include "mixsup/train/init.hpp"

#include "train_ops.hpp"

namespace mixsup::train::ops {

namespace {

std::size_t fan_in(const nn::Node& node, std::size_t in_channels) {
  return fan_in_conv2d(static_cast<std::size_t>(node.conv.kernel), in_channels);
}

void backward(const OpBackward& a) {
  const nn::Tensor gin = a.sink.target(0);
  conv2d_backward(a.node.conv, a.inputs[0], a.weight, a.grad, gin, a.grad_weight, a.grad_bias);
  a.sink.commit(0);
}

}  // namespace

const TrainOpDef kConv2d{nn::OpKind::conv2d, fan_in, backward, false};

}  // namespace mixsup::train::ops
