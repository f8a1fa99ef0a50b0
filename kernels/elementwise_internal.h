// What elementwise.cc dispatches to on each instruction set. Not part of the public API; only the
// files of kernels/ (and the tests, which compare every path with the scalar functions) include
// it. Every path's function has the same signature, and each computes exactly what the _scalar
// one does (the same operations in the same order, no fused multiply-add), so results are
// bit-identical across paths. The AVX2 and AVX-512 functions exist on x86 builds, the NEON ones
// on aarch64; arguments are those of the public entry points, already checked.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls::kernels::internal {

// out[i] = float(in[i]) * scale.
void f32_from_u8_scalar(size_t count, const uint8_t* in, float scale, float* out);
void f32_from_u8_avx2(size_t count, const uint8_t* in, float scale, float* out);
void f32_from_u8_avx512(size_t count, const uint8_t* in, float scale, float* out);
void f32_from_u8_neon(size_t count, const uint8_t* in, float scale, float* out);

// grad[i] = output[i] > 0 ? grad[i] : 0.
void f32_relu_backward_scalar(size_t count, const float* output, float* grad);
void f32_relu_backward_avx2(size_t count, const float* output, float* grad);
void f32_relu_backward_avx512(size_t count, const float* output, float* grad);
void f32_relu_backward_neon(size_t count, const float* output, float* grad);

// grad_bias[c] = grad[0][c] + grad[1][c] + ..., in row order.
void f32_column_sum_scalar(int rows, int cols, const float* grad, float* grad_bias);
void f32_column_sum_avx2(int rows, int cols, const float* grad, float* grad_bias);
void f32_column_sum_avx512(int rows, int cols, const float* grad, float* grad_bias);
void f32_column_sum_neon(int rows, int cols, const float* grad, float* grad_bias);

// One centred RMSProp step over count parameters (elementwise.h).
void f32_centred_rmsprop_scalar(size_t count, float lr, float rho, float epsilon, float* p,
                                const float* grad, float* g, float* g2);
void f32_centred_rmsprop_avx2(size_t count, float lr, float rho, float epsilon, float* p,
                              const float* grad, float* g, float* g2);
void f32_centred_rmsprop_avx512(size_t count, float lr, float rho, float epsilon, float* p,
                                const float* grad, float* g, float* g2);
void f32_centred_rmsprop_neon(size_t count, float lr, float rho, float epsilon, float* p,
                              const float* grad, float* g, float* g2);

// data[r][c] = relu?(data[r][c] + bias[c]) in place; bias may be null.
void f32_bias_relu_scalar(int rows, int cols, const float* bias, bool relu, float* data);
void f32_bias_relu_avx2(int rows, int cols, const float* bias, bool relu, float* data);
void f32_bias_relu_avx512(int rows, int cols, const float* bias, bool relu, float* data);
void f32_bias_relu_neon(int rows, int cols, const float* bias, bool relu, float* data);

}  // namespace rls::kernels::internal
