#include "mixsup/train/backward.hpp"

#include "train_ops.hpp"

namespace mixsup::train::ops {

namespace {

void backward(const OpBackward& a) {
  const auto pillars = static_cast<std::size_t>(a.inputs[0].rows());
  scatter_to_bev_backward(a.coords.first(pillars), a.grad, a.sink.target(0));
  a.sink.commit(0);
}

}  // namespace

const TrainOpDef kScatterToBev{nn::OpKind::scatter_to_bev, nullptr, backward, false};

}  // namespace mixsup::train::ops
