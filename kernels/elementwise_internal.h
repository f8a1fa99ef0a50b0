// What elementwise.cc dispatches to on each instruction set. Not part of the public API; only the
// files of kernels/ include it. Each computes exactly what the scalar loop in elementwise.cc does
// (the same operations in the same order, no fused multiply-add), so results are bit-identical
// across paths.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls::kernels::internal {

void f32_from_u8_avx512(size_t count, const uint8_t* in, float scale, float* out);
void f32_relu_backward_avx512(size_t count, const float* output, float* grad);
void f32_column_sum_avx512(int rows, int cols, const float* grad, float* grad_bias);
void f32_centred_rmsprop_avx512(size_t count, float lr, float rho, float epsilon, float* p,
                                const float* grad, float* g, float* g2);

}  // namespace rls::kernels::internal
