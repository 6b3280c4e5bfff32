#pragma once
// A network declared once as a graph of named layers with named parameters. The detector
// builds its Graph from its config (models/detectors); the trainer (offline/train) executes it
// in training form (batch norm with batch statistics, kept activations, backward) and the
// runtime executes the frozen form (batch norm folded into the layer before it, activation
// fused) through FrozenGraph below. Both call the same layer kernels of models/nn, so there is
// one forward per layer and one declaration per architecture.
//
// Building a graph and planning a FrozenGraph allocate (start-up only); Graph::plan (shape
// inference) and FrozenGraph::run do not.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mixsup/nn/conv.hpp"
#include "mixsup/nn/pillars.hpp"
#include "mixsup/nn/plan.hpp"
#include "mixsup/nn/status.hpp"
#include "mixsup/nn/tensor.hpp"

namespace mixsup::nn {

enum class OpKind : std::uint8_t {
  input,             // a tensor the caller provides: point rows {rows,1,1,c} or a map
  linear,            // per-row, weight [in_c][out_c]
  conv2d,            // weight [k][k][in_c][out_c]
  conv_transpose2d,  // weight [in_c][k][k][out_c], k == stride
  relu,
  sigmoid,
  concat,          // along channels, inputs in order
  pillar_max,      // point rows -> pillar rows, through GraphInputs::pillar_of_point
  scatter_to_bev,  // pillar rows -> {batch, canvas_h, canvas_w, c}, through GraphInputs::coords
};

// For linear / conv2d / conv_transpose2d. Parameter names are "<node>.weight", "<node>.bias"
// (when bias) and, with batch_norm, "<node>.bn.gamma", "<node>.bn.beta", "<node>.bn.mean",
// "<node>.bn.var" in training. The frozen form has only "<node>.weight" and "<node>.bias"
// (always present when batch_norm or bias: the folded shift).
struct LayerOptions {
  bool bias = false;
  bool batch_norm = true;  // training: layer -> batch norm -> activation
  Activation activation = Activation::relu;
  float bn_epsilon = 1e-3F;
  float bn_momentum = 0.01F;  // running = (1 - m) running + m batch (PyTorch-style 0.01)
  // Initial value of "<node>.bias" in training (e.g. prior_bias(0.1) = -2.19 for a heatmap
  // head); ignored without bias.
  float bias_init = 0.0F;
};

struct Node {
  std::string name;
  OpKind op = OpKind::input;
  std::vector<int> inputs;         // node ids, all smaller than this node's id
  std::ptrdiff_t channels = 0;     // output channels
  Conv2dParams conv{};             // conv2d (activation field unused: see options)
  ConvTranspose2dParams deconv{};  // conv_transpose2d
  LayerOptions options{};          // linear / conv2d / conv_transpose2d
  std::ptrdiff_t canvas_h = 0;     // scatter_to_bev
  std::ptrdiff_t canvas_w = 0;     // scatter_to_bev
  bool is_output = false;

  // Whether its op registers parameter shapes (op.hpp).
  [[nodiscard]] bool has_weights() const noexcept;
  // The frozen form has a bias when training had one or a batch norm to fold.
  [[nodiscard]] bool frozen_bias() const noexcept { return options.bias || options.batch_norm; }
};

// What the caller feeds a run: one tensor per input node (in declaration order), and for
// pillar_max / scatter_to_bev the indices: pillar_of_point has one entry per row of the
// pillar_max node's input, coords one per pillar (the first `pillars` are used). The scatter
// node's canvas_h / canvas_w fix the map size; batch is the number of canvases.
struct GraphInputs {
  std::span<const ConstTensor> tensors;
  std::span<const std::int32_t> pillar_of_point;
  std::span<const BevCoord> coords;
  std::ptrdiff_t pillars = 0;
  std::ptrdiff_t batch = 1;
};

struct ParamSpec {
  std::string name;
  std::vector<std::int64_t> shape;
};

class Graph {
 public:
  // Builders return the new node's id. They throw std::invalid_argument for an unknown input
  // id, a duplicate name or a bad shape parameter (offline and start-up code only).
  int input(std::string name, std::ptrdiff_t channels);
  int linear(std::string name, int in, std::ptrdiff_t out_channels, LayerOptions options = {});
  // Padding kernel / 2 ("same" for odd kernels at stride 1).
  int conv2d(std::string name, int in, std::ptrdiff_t out_channels, int kernel, int stride,
             LayerOptions options = {});
  int conv_transpose2d(std::string name, int in, std::ptrdiff_t out_channels, int stride,
                       LayerOptions options = {});
  int relu(std::string name, int in);
  int sigmoid(std::string name, int in);
  int concat(std::string name, std::vector<int> ins);  // 1 to 16 inputs
  int pillar_max(std::string name, int in);
  int scatter_to_bev(std::string name, int in, std::ptrdiff_t canvas_h, std::ptrdiff_t canvas_w);
  void mark_output(int node);

  [[nodiscard]] const std::vector<Node>& nodes() const noexcept { return nodes_; }
  [[nodiscard]] std::vector<int> outputs() const;                // ids in declaration order
  [[nodiscard]] int find(std::string_view name) const noexcept;  // -1 if absent
  // The canvas of the first scatter_to_bev node (0 without one).
  [[nodiscard]] std::ptrdiff_t canvas_h() const noexcept { return canvas_h_; }
  [[nodiscard]] std::ptrdiff_t canvas_w() const noexcept { return canvas_w_; }

  // Parameters of the training form and of the frozen form, in node order. Shapes: linear
  // weight [in][out], conv2d [k][k][in][out], conv_transpose2d [in][k][k][out]; bias and the
  // four batch-norm tensors [out]. Training lists, per layer: weight, bias (when bias), then
  // bn.gamma, bn.beta, bn.mean, bn.var (when batch_norm; mean and var are running statistics,
  // not trained).
  [[nodiscard]] std::vector<ParamSpec> training_params() const;
  [[nodiscard]] std::vector<ParamSpec> frozen_params() const;

  [[nodiscard]] std::vector<int> input_ids() const;  // input nodes in declaration order
  // For every node the id of the last node that reads it (-1: none). Outputs are not special
  // here; FrozenGraph keeps them alive to the end.
  [[nodiscard]] std::vector<int> last_reader() const;

  // Shape inference for given input shapes (one per input node, in order), pillar count and
  // batch: every node's output shape and forward scratch into `out` (one per node). Returns the
  // first failing node's status (its id in *failed_node when given); never allocates, so the
  // runtime checks each frame's actual sizes with it. The same shapes hold in training form.
  [[nodiscard]] Status plan(std::span<const Shape> input_shapes, std::ptrdiff_t pillars,
                            std::ptrdiff_t batch, std::span<LayerPlan> out,
                            int* failed_node = nullptr) const noexcept;

 private:
  int add(Node node);
  [[nodiscard]] const Node& at(int id, const char* what) const;
  std::vector<Node> nodes_;
  std::ptrdiff_t canvas_h_ = 0;
  std::ptrdiff_t canvas_w_ = 0;
};

}  // namespace mixsup::nn
