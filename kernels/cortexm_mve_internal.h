// The Cortex-M Helium (MVE, Armv8.1-M: Cortex-M55/M85) entry points of the kernel table's
// cortexm-mve path, on arguments the dispatchers (direct_s16.cc, quantize.cc) have validated. Only
// the int8 network's inference has MVE code; every other entry runs its scalar code on that path.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/conv2d.h"
#include "runtime/status.h"

namespace rls::kernels::internal {

// The int16-activation layers (kernels/direct_s16.h), as the table's s16_conv2d and s16_dense
// entries. They take every shape (the `bool` of the entry type is always true); the convolution
// gathers three pixels' patches into the scratch the dispatcher sizes, the dense layer needs none
// (VLDRB widens the int8 weights as it loads them).
bool s16_conv2d_cortexm_mve(const Conv2dShape& shape, const int16_t* input, float input_scale,
                            const int8_t* weights, const float* w_scales, const float* bias,
                            bool relu, float* output, void* scratch, size_t scratch_bytes);
bool s16_dense_cortexm_mve(int batch, int in, int out, const int16_t* x, float x_scale,
                           const int8_t* weights, const float* w_scales, const float* bias,
                           bool relu, float* y, void* scratch, size_t scratch_bytes);

// kernels/quantize.h's activation quantisation and frame widening, bit for bit the scalar code's
// (quantize_scalar.cc), four and eight values an instruction.
Status s16_quantize_dynamic_cortexm_mve(int count, const float* y, int q_max, int16_t* q,
                                        float* scale);
void s16_widen_u8_cortexm_mve(int count, const uint8_t* bytes, int16_t* q);

}  // namespace rls::kernels::internal
