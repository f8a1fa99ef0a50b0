// Direct convolutions and dense layers for batch-1 inference in a small arena: no im2col matrix and
// no packed panels, so they need no scratch at all (the *_scratch_bytes queries return 0). With
// NHWC activations, [out_c][kh][kw][in_c] weights and no padding, the part of one output pixel's
// patch under one kernel row is contiguous in both the input and the weights, so a convolution is
// kh dot products of kw*in_c elements per output value. This is what firmware runs; the training
// path keeps the im2col + GEMM kernels of conv2d.h.
//
// Only pad == 0 is supported (the DQN has no padding): other shapes are kUnimplemented.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/conv2d.h"
#include "runtime/status.h"

namespace rls::kernels {

size_t direct_conv2d_scratch_bytes(const Conv2dShape& shape);  // 0

// f32: output[b][oy][ox][oc] = relu?(bias[oc] + sum w * input); input f32 NHWC.
Status f32_conv2d_direct(const Conv2dShape& shape, const float* input, const float* weights,
                         const float* bias, bool relu, float* output);
// The same with a uint8 input whose real value is input_scale * byte (the frame: 1/255).
Status f32_conv2d_direct_u8(const Conv2dShape& shape, const uint8_t* input, float input_scale,
                            const float* weights, const float* bias, bool relu, float* output);
// int8 weights, uint8 activations (kernels/quantize.h), f32 output:
//   output = relu?(bias[oc] + input_scale * w_scales[oc] * sum q_w * q_in)
Status s8_conv2d_direct(const Conv2dShape& shape, const uint8_t* input, float input_scale,
                        const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                        float* output);

// f32 dense layer for `batch` rows: y[b][o] = relu?(bias[o] + sum_i w[o][i] * x[b][i]).
Status f32_dense_direct(int batch, int in, int out, const float* x, const float* weights,
                        const float* bias, bool relu, float* y);

}  // namespace rls::kernels
