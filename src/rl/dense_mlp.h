// Forward and backward passes of the learners' small MLPs (Linear, ReLU, …, Linear) written by
// hand on raw float buffers: one OpenBLAS sgemm per layer and direction, bias and ReLU fused
// into the loops around it, no autograd graph and no per-operation dispatch. At width 64 a
// LibTorch update spends most of its time dispatching operations, not multiplying
// (docs/performance.md); these passes spend it in sgemm. The parameters are read from, and the
// gradients written to, packed buffers laid out as PackedParameters packs a module
// (networks.h), so LibTorch still owns the parameters (checkpoints, the optimiser) and is the
// reference the tests compare these gradients with.
#pragma once

#include <cstdint>
#include <vector>

namespace auvtrack::rl {

class MlpImpl;
class PackedParameters;

// Where one Linear layer's parameters sit in a packed buffer (in floats from its start): the
// weight [out, in] row-major, as torch::nn::Linear stores it, and the bias [out].
struct DenseLayer {
  std::int64_t weight_offset = 0;
  std::int64_t bias_offset = 0;
  int in = 1;
  int out = 1;
};

// The activations of one forward pass, kept for its backward pass. Reused across passes of at
// most the rows it was sized for (no allocation per update).
struct DenseMlpPass {
  int rows = 0;
  const float* input = nullptr;            // [rows, in], owned by the caller
  std::vector<std::vector<float>> hidden;  // post-ReLU output of each hidden layer
  std::vector<float> output;               // [rows, out] of the last layer (no activation)
  std::vector<float> delta, delta_next;    // backward scratch, [rows, widest layer]
  std::vector<float> bias_gradient;        // [widest layer], column sums of a delta
};

class DenseMlp {
 public:
  DenseMlp() = default;
  explicit DenseMlp(std::vector<DenseLayer> layers);
  // The layers of `mlp`, located in `packed` (whose buffer the mlp's parameters alias).
  static DenseMlp of(const MlpImpl& mlp, const PackedParameters& packed);

  int input_size() const { return layers_.front().in; }
  int output_size() const { return layers_.back().out; }
  const std::vector<DenseLayer>& layers() const { return layers_; }

  // Sizes `pass` for up to max_rows rows.
  void reserve(DenseMlpPass& pass, int max_rows) const;

  // pass.output ← MLP(input) for `rows` rows of `input` [rows, in] (kept alive until the
  // backward pass), with the parameters in `params`.
  void forward(const float* params, const float* input, int rows, DenseMlpPass& pass) const;

  // Backward pass from d_output [rows, out] = ∂loss/∂output of the last forward on `pass`.
  // If `grads` is given, the weight and bias gradients are written (not added) into it at the
  // layers' offsets. If `d_input` is given, the gradient of the input's columns
  // [first_input_column, first_input_column + input_columns) is written to it, [rows,
  // input_columns]; the rest of the first layer's input gradient is never computed.
  void backward(const float* params, const float* d_output, DenseMlpPass& pass, float* grads,
                float* d_input = nullptr, int first_input_column = 0, int input_columns = 0) const;

 private:
  std::vector<DenseLayer> layers_;
  int widest_ = 1;
};

}  // namespace auvtrack::rl
