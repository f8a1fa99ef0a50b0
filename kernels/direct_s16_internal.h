// Shared by the int16-activation paths (kernels/direct_s16.h): the epilogue every path applies to
// an exact int32 sum, and the per-ISA entry points the dispatcher (direct_s16.cc) routes to.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {

// One expression for every path: float(sum) * scale + bias, then ReLU. scale is
// input_scale * w_scales[oc], computed by the caller in that order.
inline float s16_epilogue(int32_t sum, float scale, const float* bias, int oc, bool relu) {
  float v = static_cast<float>(sum) * scale + (bias != nullptr ? bias[oc] : 0.0f);
  if (relu && !(v > 0)) v = 0;
  return v;
}

// sum[r] = sum_p x[p] * w[r * k + p] for r < rows, int32 wrapping (host SIMD micro-kernels: x is
// a contiguous patch or input row, w `rows` contiguous weight rows of k int8).
void s16s8_gemv_avx2(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum);
void s16s8_gemv_avx512_vnni(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum);
void s16s8_gemv_neon(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum);

// The whole layers as the kernel table's s16_conv2d and s16_dense entries, on arguments
// direct_s16.cc has validated (true: they took the layer).
// Host SIMD paths (direct_s16.cc): per output pixel the patch gathered into a contiguous row of
// scratch, then the active path's s16s8_gemv over the output channels (dense layers: on the
// input row in place).
bool s16_conv2d_gathered(const Conv2dShape& shape, const int16_t* input, float input_scale,
                         const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                         float* output, void* scratch, size_t scratch_bytes);
bool s16_dense_gathered(int batch, int in, int out, const int16_t* x, float x_scale,
                        const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                        float* y, void* scratch, size_t scratch_bytes);
// The scalar path: the references of kernels/direct_s16.h.
bool s16_conv2d_reference_layer(const Conv2dShape& shape, const int16_t* input, float input_scale,
                                const int8_t* weights, const float* w_scales, const float* bias,
                                bool relu, float* output, void* scratch, size_t scratch_bytes);
bool s16_dense_reference_layer(int batch, int in, int out, const int16_t* x, float x_scale,
                               const int8_t* weights, const float* w_scales, const float* bias,
                               bool relu, float* y, void* scratch, size_t scratch_bytes);
// Cortex-M DSP (SMLAD; direct_cortexm_dsp_conv.cc, _dense.cc): whole layers, because their loop
// order differs. The convolution widens four output channels' weights at a time into scratch and
// runs 4x1 tiles (four channels, one pixel); the dense layer reorders the input row into scratch
// and runs three weight rows per input load. false: shape, alignment or scratch outside what the
// loops handle; the dispatcher then runs the reference. (Helium's: cortexm_mve_internal.h.)
bool s16_conv2d_cortexm_dsp(const Conv2dShape& shape, const int16_t* input, float input_scale,
                            const int8_t* weights, const float* w_scales, const float* bias,
                            bool relu, float* output, void* scratch, size_t scratch_bytes);
bool s16_dense_cortexm_dsp(int batch, int in, int out, const int16_t* x, float x_scale,
                           const int8_t* weights, const float* w_scales, const float* bias,
                           bool relu, float* y, void* scratch, size_t scratch_bytes);

}  // namespace rls::kernels::internal
