#include "rl/dense_mlp.h"

#include <cblas.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "rl/networks.h"

namespace auvtrack::rl {

DenseMlp::DenseMlp(std::vector<DenseLayer> layers) : layers_(std::move(layers)) {
  if (layers_.empty()) throw std::invalid_argument("a dense MLP needs at least one layer");
  for (std::size_t k = 0; k < layers_.size(); ++k) {
    if (k > 0 && layers_[k].in != layers_[k - 1].out) {
      throw std::invalid_argument("dense MLP layer sizes do not chain");
    }
    widest_ = std::max({widest_, layers_[k].in, layers_[k].out});
  }
}

DenseMlp DenseMlp::of(const MlpImpl& mlp, const PackedParameters& packed) {
  const float* base = packed.values().data_ptr<float>();
  const std::int64_t size = packed.size();
  auto offset_of = [&](const torch::Tensor& parameter) {
    const std::int64_t offset = parameter.data_ptr<float>() - base;
    if (offset < 0 || offset + parameter.numel() > size || !parameter.is_contiguous()) {
      throw std::invalid_argument("the MLP's parameters are not in this packed buffer");
    }
    return offset;
  };
  std::vector<DenseLayer> layers;
  for (const torch::nn::Linear& linear : mlp.layers()) {
    const torch::Tensor& weight = linear->weight;
    layers.push_back(DenseLayer{.weight_offset = offset_of(weight),
                                .bias_offset = offset_of(linear->bias),
                                .in = static_cast<int>(weight.size(1)),
                                .out = static_cast<int>(weight.size(0))});
  }
  return DenseMlp(std::move(layers));
}

void DenseMlp::reserve(DenseMlpPass& pass, int max_rows) const {
  const auto rows = static_cast<std::size_t>(max_rows);
  pass.hidden.resize(layers_.size() - 1);
  for (std::size_t k = 0; k + 1 < layers_.size(); ++k) {
    pass.hidden[k].resize(rows * static_cast<std::size_t>(layers_[k].out));
  }
  pass.output.resize(rows * static_cast<std::size_t>(output_size()));
  pass.delta.resize(rows * static_cast<std::size_t>(widest_));
  pass.delta_next.resize(rows * static_cast<std::size_t>(widest_));
  pass.bias_gradient.resize(static_cast<std::size_t>(widest_));
}

void DenseMlp::forward(const float* params, const float* input, int rows,
                       DenseMlpPass& pass) const {
  if (static_cast<std::size_t>(rows) * static_cast<std::size_t>(output_size()) >
      pass.output.size()) {
    throw std::invalid_argument("dense MLP pass sized for fewer rows");
  }
  pass.rows = rows;
  pass.input = input;
  const float* x = input;
  for (std::size_t k = 0; k < layers_.size(); ++k) {
    const DenseLayer& layer = layers_[k];
    const bool last = k + 1 == layers_.size();
    float* y = last ? pass.output.data() : pass.hidden[k].data();
    const float* bias = params + layer.bias_offset;
    for (int r = 0; r < rows; ++r) std::copy(bias, bias + layer.out, y + r * layer.out);
    // y = x·Wᵀ + b: W is [out, in] row-major, the layout of torch::nn::Linear.
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, rows, layer.out, layer.in, 1.0F, x,
                layer.in, params + layer.weight_offset, layer.in, 1.0F, y, layer.out);
    if (!last) {
      const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(layer.out);
      float* __restrict hidden = y;
      for (std::size_t i = 0; i < n; ++i) hidden[i] = hidden[i] > 0.0F ? hidden[i] : 0.0F;
    }
    x = y;
  }
}

void DenseMlp::backward(const float* params, const float* d_output, DenseMlpPass& pass,
                        float* grads, float* d_input, int first_input_column,
                        int input_columns) const {
  const int rows = pass.rows;
  if (d_input != nullptr && (first_input_column < 0 || input_columns < 1 ||
                             first_input_column + input_columns > input_size())) {
    throw std::invalid_argument("dense MLP input-gradient columns out of range");
  }
  std::copy(d_output, d_output + static_cast<std::size_t>(rows) * output_size(),
            pass.delta.begin());
  for (std::size_t k = layers_.size(); k-- > 0;) {
    const DenseLayer& layer = layers_[k];
    const float* x = k == 0 ? pass.input : pass.hidden[k - 1].data();
    const float* weight = params + layer.weight_offset;
    const float* delta = pass.delta.data();
    if (grads != nullptr) {
      // ∂W = δᵀ·x [out, in]; ∂b = Σ_rows δ.
      cblas_sgemm(CblasRowMajor, CblasTrans, CblasNoTrans, layer.out, layer.in, rows, 1.0F, delta,
                  layer.out, x, layer.in, 0.0F, grads + layer.weight_offset, layer.in);
      float* __restrict bias_gradient = pass.bias_gradient.data();
      std::fill(bias_gradient, bias_gradient + layer.out, 0.0F);
      for (int r = 0; r < rows; ++r) {
        const float* __restrict row = delta + r * layer.out;
        for (int j = 0; j < layer.out; ++j) bias_gradient[j] += row[j];
      }
      std::copy(bias_gradient, bias_gradient + layer.out, grads + layer.bias_offset);
    }
    if (k == 0) {
      if (d_input != nullptr) {
        // Only the requested input columns: δ·W[:, first:first+count].
        cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, rows, input_columns, layer.out, 1.0F,
                    delta, layer.out, weight + first_input_column, layer.in, 0.0F, d_input,
                    input_columns);
      }
      break;
    }
    // δ_prev = (δ·W) ⊙ [x > 0]: x is the previous layer's post-ReLU output.
    float* __restrict delta_prev = pass.delta_next.data();
    cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, rows, layer.in, layer.out, 1.0F, delta,
                layer.out, weight, layer.in, 0.0F, delta_prev, layer.in);
    const std::size_t n = static_cast<std::size_t>(rows) * static_cast<std::size_t>(layer.in);
    const float* __restrict active = x;
    for (std::size_t i = 0; i < n; ++i) delta_prev[i] = active[i] > 0.0F ? delta_prev[i] : 0.0F;
    std::swap(pass.delta, pass.delta_next);
  }
}

}  // namespace auvtrack::rl
