// AVX2 versions of the elementwise loops (elementwise_loops.h over simd_avx2.h's 8-lane type): the
// frame conversion, the ReLU mask, the bias gradients' column sums, centred RMSProp and the bias
// and ReLU of a layer's output, with the scalar loops' bits.
// Compiled with -mavx2 -mfma (this file only); reached only after cpuid said so. The loops use no
// FMA: the flag only comes with the path.
#include "kernels/elementwise_internal.h"
#include "kernels/elementwise_loops.h"
#include "kernels/simd_avx2.h"

namespace rls::kernels::internal {

void f32_from_u8_avx2(size_t count, const uint8_t* in, float scale, float* out) {
  from_u8_loop<VecAvx2>(count, in, scale, out);
}

void f32_relu_backward_avx2(size_t count, const float* output, float* grad) {
  relu_backward_loop<VecAvx2>(count, output, grad);
}

void f32_column_sum_avx2(int rows, int cols, const float* grad, float* grad_bias) {
  column_sum_loop<VecAvx2>(rows, cols, grad, grad_bias);
}

void f32_centred_rmsprop_avx2(size_t count, float lr, float rho, float epsilon, float* p,
                              const float* grad, float* g, float* g2) {
  centred_rmsprop_loop<VecAvx2>(count, lr, rho, epsilon, p, grad, g, g2);
}

void f32_bias_relu_avx2(int rows, int cols, const float* bias, bool relu, float* data) {
  bias_relu_loop<VecAvx2>(rows, cols, bias, relu, data);
}

}  // namespace rls::kernels::internal
