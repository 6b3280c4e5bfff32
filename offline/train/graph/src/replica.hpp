#pragma once
// What the trainer's executor, backward and optimiser share: one replica's activations and
// gradients, and the buffer helpers. Private to graph/src.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "mixsup/nn/aligned_buffer.hpp"
#include "mixsup/nn/graph.hpp"
#include "mixsup/nn/tensor.hpp"
#include "mixsup/train/graph_trainer.hpp"

namespace mixsup::train {

namespace detail {

// Buffers only grow: a step reuses the pages of the last one.
inline void ensure(nn::AlignedBuffer& b, std::size_t floats) {
  if (b.size() < floats) {
    b = nn::AlignedBuffer(floats);
  }
}

inline nn::Tensor view(nn::AlignedBuffer& b, nn::Shape shape) {
  ensure(b, shape.size());
  nn::Tensor t;
  if (nn::make_view(b.span(), shape, t) != nn::Status::ok) {
    throw TrainError("graph trainer: cannot view a buffer of " + std::to_string(b.size()) +
                     " floats");
  }
  return t;
}

inline void check(nn::Status s, const nn::Node& node, const char* what) {
  if (s != nn::Status::ok) {
    throw TrainError("graph node '" + node.name + "' " + what + ": " +
                     std::string(nn::describe(s)));
  }
}

}  // namespace detail

struct GraphTrainer::Replica {
  std::vector<nn::AlignedBuffer> pre;   // per layer with batch norm: the layer's output (BN input)
  std::vector<nn::AlignedBuffer> out;   // per node: its output (inputs: unused)
  std::vector<nn::AlignedBuffer> grad;  // per node: d loss / d output
  std::vector<nn::AlignedBuffer> tmp;   // per node: a contribution to be added into grad
  std::vector<char> grad_written;
  std::vector<nn::AlignedBuffer> mean;  // per batch-norm layer: the batch statistics
  std::vector<nn::AlignedBuffer> var;
  std::vector<std::vector<std::int32_t>> argmax;            // per op that keeps one
  std::vector<std::vector<nn::AlignedBuffer>> input_parts;  // per node: GradSink::part buffers
  std::vector<nn::LayerPlan> plans;
  std::vector<nn::Shape> input_shapes;
  std::vector<nn::ConstTensor> views;
  std::vector<nn::ConstTensor> outputs;
  std::vector<nn::AlignedBuffer> out_grad;  // step(): the loss's gradients, one per output
  nn::AlignedBuffer scratch;
  std::vector<std::vector<float>> param_grad;  // per param (empty for running statistics)
  nn::GraphInputs inputs;
  bool has_forward = false;
  // Run by another process: param_grad, mean, var and has_forward were received, and the rows
  // of its batch statistics (per node) with them, for it has no plans.
  bool remote = false;
  std::vector<double> remote_rows;

  explicit Replica(std::size_t nodes)
      : pre(nodes),
        out(nodes),
        grad(nodes),
        tmp(nodes),
        grad_written(nodes, 0),
        mean(nodes),
        var(nodes),
        argmax(nodes),
        input_parts(nodes),
        plans(nodes),
        views(nodes) {}
};

}  // namespace mixsup::train
