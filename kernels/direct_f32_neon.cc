// The f32 direct layers on NEON (aarch64 builds only; every aarch64 CPU has it): direct_f32_loops.h
// over VecNeon's 4 lanes.
#include "kernels/direct_f32_internal.h"
#include "kernels/direct_f32_loops.h"
#include "kernels/simd_neon.h"

namespace rls::kernels::internal {

void f32_conv2d_direct_neon(const Conv2dShape& s, const float* input, const float* weights,
                            const float* bias, bool relu, float* output) {
  conv_direct<VecNeon>(s, input, 1.0f, weights, bias, relu, output);
}

void f32_conv2d_direct_u8_neon(const Conv2dShape& s, const uint8_t* input, float input_scale,
                               const float* weights, const float* bias, bool relu, float* output) {
  conv_direct<VecNeon>(s, input, input_scale, weights, bias, relu, output);
}

void f32_dense_direct_neon(int batch, int in, int out, const float* x, const float* weights,
                           const float* bias, bool relu, float* y) {
  dense_direct<VecNeon>(batch, in, out, x, weights, bias, relu, y);
}

}  // namespace rls::kernels::internal
