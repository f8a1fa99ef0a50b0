// The reference loops of the elementwise kernels that have vector versions: plain float
// operations in the order the vector paths (elementwise_loops.h) repeat exactly. Built with the
// baseline flags and no floating-point contraction; the compiler may vectorise them, which
// changes no bits.
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "kernels/elementwise_internal.h"

namespace rls::kernels::internal {

void f32_from_u8_scalar(size_t count, const uint8_t* in, float scale, float* out) {
  for (size_t i = 0; i < count; ++i)
    out[i] = static_cast<float>(in[i]) * scale;
}

void f32_relu_backward_scalar(size_t count, const float* output, float* grad) {
  for (size_t i = 0; i < count; ++i)
    grad[i] = output[i] > 0.0f ? grad[i] : 0.0f;
}

void f32_column_sum_scalar(int rows, int cols, const float* grad, float* grad_bias) {
  // Row order, one running sum per column: the inner loop vectorises across columns.
  for (int c = 0; c < cols; ++c)
    grad_bias[c] = grad[c];
  for (int r = 1; r < rows; ++r) {
    const float* row = grad + static_cast<ptrdiff_t>(r) * cols;
    for (int c = 0; c < cols; ++c)
      grad_bias[c] += row[c];
  }
}

void f32_centred_rmsprop_scalar(size_t count, float lr, float rho, float epsilon,
                                float* __restrict p, const float* __restrict grad,
                                float* __restrict g, float* __restrict g2) {
  const float one_minus_rho = 1.0f - rho;
  for (size_t i = 0; i < count; ++i) {
    const float d = grad[i];
    const float gi = rho * g[i] + one_minus_rho * d;
    const float g2i = rho * g2[i] + one_minus_rho * d * d;
    g[i] = gi;
    g2[i] = g2i;
    p[i] -= lr * d / std::sqrt(g2i - gi * gi + epsilon);
  }
}

void f32_bias_relu_scalar(int rows, int cols, const float* bias, bool relu, float* data) {
  for (int r = 0; r < rows; ++r) {
    float* row = data + static_cast<ptrdiff_t>(r) * cols;
    if (bias != nullptr) {
      for (int c = 0; c < cols; ++c)
        row[c] += bias[c];
    }
    if (relu) {
      for (int c = 0; c < cols; ++c)
        row[c] = row[c] > 0.0f ? row[c] : 0.0f;
    }
  }
}

}  // namespace rls::kernels::internal
