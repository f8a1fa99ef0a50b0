// NEON versions of the elementwise loops (elementwise_loops.h over simd_neon.h's 4-lane type):
// the frame conversion, the ReLU mask, the bias gradients' column sums, centred RMSProp and the
// bias and ReLU of a layer's output, with the scalar loops' bits (no FMA: the library is built
// with -ffp-contract=off, so vmulq and vaddq are not fused either).
// Built on aarch64 only, where NEON is part of the baseline.
#include "kernels/elementwise_internal.h"
#include "kernels/elementwise_loops.h"
#include "kernels/simd_neon.h"

namespace rls::kernels::internal {

void f32_from_u8_neon(size_t count, const uint8_t* in, float scale, float* out) {
  from_u8_loop<VecNeon>(count, in, scale, out);
}

void f32_relu_backward_neon(size_t count, const float* output, float* grad) {
  relu_backward_loop<VecNeon>(count, output, grad);
}

void f32_column_sum_neon(int rows, int cols, const float* grad, float* grad_bias) {
  column_sum_loop<VecNeon>(rows, cols, grad, grad_bias);
}

void f32_centred_rmsprop_neon(size_t count, float lr, float rho, float epsilon, float* p,
                              const float* grad, float* g, float* g2) {
  centred_rmsprop_loop<VecNeon>(count, lr, rho, epsilon, p, grad, g, g2);
}

void f32_bias_relu_neon(int rows, int cols, const float* bias, bool relu, float* data) {
  bias_relu_loop<VecNeon>(rows, cols, bias, relu, data);
}

}  // namespace rls::kernels::internal
