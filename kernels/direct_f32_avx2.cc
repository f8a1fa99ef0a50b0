// The f32 direct layers on AVX2+FMA (compiled with -mavx2 -mfma, this file only; reached only
// after cpuid said so): direct_f32_loops.h over VecAvx2's 8 lanes.
#include "kernels/direct_f32_internal.h"
#include "kernels/direct_f32_loops.h"
#include "kernels/simd_avx2.h"

namespace rls::kernels::internal {

void f32_conv2d_direct_avx2(const Conv2dShape& s, const float* input, const float* weights,
                            const float* bias, bool relu, float* output) {
  conv_direct<VecAvx2>(s, input, 1.0f, weights, bias, relu, output);
}

void f32_conv2d_direct_u8_avx2(const Conv2dShape& s, const uint8_t* input, float input_scale,
                               const float* weights, const float* bias, bool relu, float* output) {
  conv_direct<VecAvx2>(s, input, input_scale, weights, bias, relu, output);
}

void f32_dense_direct_avx2(int batch, int in, int out, const float* x, const float* weights,
                           const float* bias, bool relu, float* y) {
  dense_direct<VecAvx2>(batch, in, out, x, weights, bias, relu, y);
}

}  // namespace rls::kernels::internal
