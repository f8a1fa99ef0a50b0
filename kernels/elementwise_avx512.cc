// AVX-512 versions of the elementwise loops (elementwise_loops.h over simd_avx512.h's 16-lane
// type): the frame conversion, the ReLU mask, the bias gradients' column sums, centred RMSProp
// over 1.68 M parameters (memory-bound, 7 streams) and the bias and ReLU of a layer's output.
// Plain multiplies and adds, correctly rounded sqrt and divide: the scalar loops' bits exactly.
// Compiled with the AVX-512 flags (this file only); reached only after cpuid said so.
#include "kernels/elementwise_internal.h"
#include "kernels/elementwise_loops.h"
#include "kernels/simd_avx512.h"

namespace rls::kernels::internal {

void f32_from_u8_avx512(size_t count, const uint8_t* in, float scale, float* out) {
  from_u8_loop<VecAvx512>(count, in, scale, out);
}

void f32_relu_backward_avx512(size_t count, const float* output, float* grad) {
  relu_backward_loop<VecAvx512>(count, output, grad);
}

void f32_column_sum_avx512(int rows, int cols, const float* grad, float* grad_bias) {
  column_sum_loop<VecAvx512>(rows, cols, grad, grad_bias);
}

void f32_centred_rmsprop_avx512(size_t count, float lr, float rho, float epsilon, float* p,
                                const float* grad, float* g, float* g2) {
  centred_rmsprop_loop<VecAvx512>(count, lr, rho, epsilon, p, grad, g, g2);
}

void f32_bias_relu_avx512(int rows, int cols, const float* bias, bool relu, float* data) {
  bias_relu_loop<VecAvx512>(rows, cols, bias, relu, data);
}

}  // namespace rls::kernels::internal
