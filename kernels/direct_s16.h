// Batch-1 inference layers with int16 activations and int8 weights ("W8A16", the arithmetic of
// CMSIS-NN's s16 kernels): every product q_x * q_w is summed exactly in int32, then
//   output = relu?(bias[oc] + (input_scale * w_scales[oc]) * sum)            (f32)
// with the int32 sum converted to float once. The sums are exact, so every path (scalar, AVX2,
// AVX-512 VNNI, NEON, Cortex-M DSP, Cortex-M Helium) gives the same bits: the order of an integer
// sum does not matter and the epilogue is the same expression everywhere (built with
// -ffp-contract=off, the default of -std=c++17, so no path fuses it into an FMA).
//
// Exactness needs sum |q_x * q_w| < 2^31: with |q_w| <= 127, an activation integer of at most
// s16_activation_max(k) for a dot product of k terms (kernels/quantize.h makes such activations).
// Inputs outside that range wrap modulo 2^32 the same way on every path (never undefined
// behaviour), so the result is still path-independent, only no longer the real sum.
//
// Layouts as in kernels/direct.h: NHWC activations, [out_c][kh][kw][in_c] and [out][in] weights,
// pad 0 only. Scratch: the caller's, at least *_scratch_bytes (the most any path needs, so a plan
// made on one machine fits another), 8-byte aligned.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/conv2d.h"
#include "runtime/status.h"

namespace rls::kernels {

size_t s16_conv2d_direct_scratch_bytes(const Conv2dShape& shape);
Status s16_conv2d_direct(const Conv2dShape& shape, const int16_t* input, float input_scale,
                         const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                         float* output, void* scratch, size_t scratch_bytes);

size_t s16_dense_direct_scratch_bytes(int in, int out);
// y[b][o] = relu?(bias[o] + (x_scale * w_scales[o]) * sum_i q_w[o][i] * q_x[b][i])
Status s16_dense_direct(int batch, int in, int out, const int16_t* x, float x_scale,
                        const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                        float* y, void* scratch, size_t scratch_bytes);

// The scalar references: plain loops over the definition, no scratch. Every other path is tested
// against these, bit for bit.
void s16_conv2d_direct_reference(const Conv2dShape& shape, const int16_t* input, float input_scale,
                                 const int8_t* weights, const float* w_scales, const float* bias,
                                 bool relu, float* output);
void s16_dense_direct_reference(int batch, int in, int out, const int16_t* x, float x_scale,
                                const int8_t* weights, const float* w_scales, const float* bias,
                                bool relu, float* y);

}  // namespace rls::kernels
