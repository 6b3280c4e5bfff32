#pragma once
// The training half of every op, registered once per OpKind next to models/nn's forward half
// (mixsup/nn/op.hpp): the backward and what the trainer needs around it. The executor, the
// backward pass and the initialisation dispatch through this table, so an op's training side
// is one file in this folder and the trainer itself never switches on OpKind.

#include <cstddef>
#include <cstdint>
#include <span>

#include "mixsup/nn/graph.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::train::ops {

// Where an op's input gradients go. A node read by several later nodes sums their
// contributions, so an op asks for the target of input k, writes it, then commits it.
class GradSink {
 public:
  // Empty (no data) for a graph input: it gets no gradient.
  virtual nn::Tensor target(std::size_t input) = 0;
  virtual void commit(std::size_t input) = 0;
  // A buffer of input k's shape owned by this node, for ops that must write every part before
  // committing any (concat of an input listed twice).
  virtual nn::Tensor part(std::size_t input) = 0;

 protected:
  GradSink() = default;
  GradSink(const GradSink&) = default;
  GradSink& operator=(const GradSink&) = default;
  ~GradSink() = default;
};

struct OpBackward {
  const nn::Node& node;
  std::span<const nn::ConstTensor> inputs;  // the forward's inputs
  nn::ConstTensor output;                   // the forward's output, after the activation
  // d loss / d the op's own output: for a layer with weights already through its activation
  // and batch norm, which the trainer differentiates itself. May be overwritten.
  nn::Tensor grad;
  std::span<const float> weight;  // empty without parameters
  std::span<float> grad_weight;   // accumulated (+=)
  std::span<float> grad_bias;     // accumulated; empty without a bias
  std::span<const std::int32_t> argmax;
  std::span<const nn::BevCoord> coords;
  GradSink& sink;
};

struct TrainOpDef {
  nn::OpKind kind;
  // Kaiming's fan-in of "<node>.weight"; exactly the ops that register a weight shape.
  std::size_t (*fan_in)(const nn::Node& node, std::size_t in_channels);
  void (*backward)(const OpBackward& args);  // nullptr for input nodes
  bool keeps_argmax;                         // the forward keeps an argmax of its output's size
};

[[nodiscard]] const TrainOpDef& train_op_def(nn::OpKind kind) noexcept;

// Throws TrainError when an OpKind has no entry, one at another kind's index, a backward
// missing, or a fan-in that does not match the forward's parameters. The trainer calls it at
// construction.
void check_train_op_registry();

extern const TrainOpDef kInput;
extern const TrainOpDef kLinear;
extern const TrainOpDef kConv2d;
extern const TrainOpDef kConvTranspose2d;
extern const TrainOpDef kRelu;
extern const TrainOpDef kSigmoid;
extern const TrainOpDef kConcat;
extern const TrainOpDef kPillarMax;
extern const TrainOpDef kScatterToBev;

}  // namespace mixsup::train::ops
