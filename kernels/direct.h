// Direct convolutions and dense layers for batch-1 inference in a small arena: no im2col matrix and
// no packed panels, so they need no scratch at all. With NHWC activations, [out_c][kh][kw][in_c]
// weights and no padding, the part of one output pixel's patch under one kernel row is contiguous
// in both the input and the weights, so a convolution is kh dot products of kw*in_c elements per
// output value. This is what firmware runs; the training
// path keeps the im2col + GEMM kernels of conv2d.h.
//
// Only pad == 0 is supported (the DQN has no padding): other shapes are kUnimplemented.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/conv2d.h"
#include "runtime/status.h"

namespace rls::kernels {

// The f32 layers (f32_conv2d_direct, f32_conv2d_direct_u8, f32_dense_direct) run SIMD loops on the
// AVX2, AVX-512 and NEON paths and the scalar loops elsewhere; the order of their sums differs by
// path, within the bound stated in direct_f32_internal.h.
// f32: output[b][oy][ox][oc] = relu?(bias[oc] + sum w * input); input f32 NHWC.
Status f32_conv2d_direct(const Conv2dShape& shape, const float* input, const float* weights,
                         const float* bias, bool relu, float* output);
// The same with a uint8 input whose real value is input_scale * byte (the frame: 1/255).
Status f32_conv2d_direct_u8(const Conv2dShape& shape, const uint8_t* input, float input_scale,
                            const float* weights, const float* bias, bool relu, float* output);
// int8 weights (kernels/quantize.h) on a uint8 input (the frame), f32 output:
//   output = relu?(bias[oc] + input_scale * w_scales[oc] * sum q_w * q_in)
Status s8_conv2d_direct(const Conv2dShape& shape, const uint8_t* input, float input_scale,
                        const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                        float* output);

// int8 weights on f32 activations (rlshape's int8 inference from conv2 on, kernels/quantize.h):
//   output = relu?(bias[oc] + w_scales[oc] * sum q_w * x)
// Each int8 weight becomes a float exactly; the sum is f32 in f32s8_dot's order.
Status s8w_conv2d_direct(const Conv2dShape& shape, const float* input, const int8_t* weights,
                         const float* w_scales, const float* bias, bool relu, float* output);
// The dense layer of the same: y[b][o] = relu?(bias[o] + w_scales[o] * sum_i q[o][i] * x[b][i]).
Status s8w_dense_direct(int batch, int in, int out, const float* x, const int8_t* weights,
                        const float* w_scales, const float* bias, bool relu, float* y);
// Largest k for which u8s8_dot's int32 sum cannot overflow (k * 255 * 127 < 2^31).
constexpr int kS8DotMaxK = 66000;
// sum_p a[p] * b[p] of uint8 by int8, exact in int32 for k <= kS8DotMaxK: conv1's inner loop on
// the frame's bytes. Portable C++ that compilers vectorise; a Cortex-M DSP build can pair its four
// partial sums into SMLAD.
int32_t u8s8_dot(const uint8_t* a, const int8_t* b, int k);
// sum_p x[p] * w[p] in f32 with four partial sums ((s0 + s1) + (s2 + s3)): the inner loop of both.
float f32s8_dot(const float* x, const int8_t* w, int k);

// f32 dense layer for `batch` rows: y[b][o] = relu?(bias[o] + sum_i w[o][i] * x[b][i]).
Status f32_dense_direct(int batch, int in, int out, const float* x, const float* weights,
                        const float* bias, bool relu, float* y);

}  // namespace rls::kernels
