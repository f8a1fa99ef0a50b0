// The per-ISA entry points of the f32 direct layers (kernels/direct.h), which direct.cc routes to
// by active_kernel_path(). Every entry of a layer has the same signature on every ISA, so a
// dispatch table can hold any of them. They assume what the public functions checked: a valid
// shape with pad 0 (conv2d_validate), batch/in/out >= 1, non-null input, weights and output; bias
// may be null. They need no scratch and write only the output.
//
// Results: the scalar loops sum each output's products in index order (the dense layer in four
// interleaved partial sums); the SIMD loops keep one FMA chain per lane (product p of a kernel row
// goes to lane p mod kLanes, a row's last partial vector zero-filled) and add the lanes once at
// the end. A product thus passes through at most ceil(K / kLanes) + log2(kLanes) + 2 roundings
// (K = kernel_h * kernel_w * in_c, or the dense layer's `in`; the 2 are the scale and the bias),
// the scalar loops' through at most K + 3, so with u = 2^-24 every path is within
// (K + 8) * u * (s * sum|w * x| + |bias|) of the exact value (to first order; s is the u8 input's
// scale, else 1). Two paths differ by at most twice that, and in practice by far less.
#pragma once

#include <cstdint>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {

// output[b][oy][ox][oc] = relu?(bias[oc] + sum w * input), input f32 NHWC.
void f32_conv2d_direct_scalar(const Conv2dShape& s, const float* input, const float* weights,
                              const float* bias, bool relu, float* output);
void f32_conv2d_direct_avx2(const Conv2dShape& s, const float* input, const float* weights,
                            const float* bias, bool relu, float* output);
void f32_conv2d_direct_avx512(const Conv2dShape& s, const float* input, const float* weights,
                              const float* bias, bool relu, float* output);
void f32_conv2d_direct_neon(const Conv2dShape& s, const float* input, const float* weights,
                            const float* bias, bool relu, float* output);

// The same on uint8 input bytes: relu?(bias[oc] + input_scale * sum w * byte).
void f32_conv2d_direct_u8_scalar(const Conv2dShape& s, const uint8_t* input, float input_scale,
                                 const float* weights, const float* bias, bool relu, float* output);
void f32_conv2d_direct_u8_avx2(const Conv2dShape& s, const uint8_t* input, float input_scale,
                               const float* weights, const float* bias, bool relu, float* output);
void f32_conv2d_direct_u8_avx512(const Conv2dShape& s, const uint8_t* input, float input_scale,
                                 const float* weights, const float* bias, bool relu, float* output);
void f32_conv2d_direct_u8_neon(const Conv2dShape& s, const uint8_t* input, float input_scale,
                               const float* weights, const float* bias, bool relu, float* output);

// y[b][o] = relu?(bias[o] + sum_i w[o][i] * x[b][i]).
void f32_dense_direct_scalar(int batch, int in, int out, const float* x, const float* weights,
                             const float* bias, bool relu, float* y);
void f32_dense_direct_avx2(int batch, int in, int out, const float* x, const float* weights,
                           const float* bias, bool relu, float* y);
void f32_dense_direct_avx512(int batch, int in, int out, const float* x, const float* weights,
                             const float* bias, bool relu, float* y);
void f32_dense_direct_neon(int batch, int in, int out, const float* x, const float* weights,
                           const float* bias, bool relu, float* y);

}  // namespace rls::kernels::internal
