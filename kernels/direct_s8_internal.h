// The int8-weight direct layers' code (kernels/direct.h), as the kernel table points at it: one
// portable version for every path, on arguments direct.cc has validated.
#pragma once

#include <cstdint>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {

void s8_conv2d_direct_scalar(const Conv2dShape& shape, const uint8_t* input, float input_scale,
                             const int8_t* weights, const float* w_scales, const float* bias,
                             bool relu, float* output);
void s8w_conv2d_direct_scalar(const Conv2dShape& shape, const float* input, const int8_t* weights,
                              const float* w_scales, const float* bias, bool relu, float* output);
void s8w_dense_direct_scalar(int batch, int in, int out, const float* x, const int8_t* weights,
                             const float* w_scales, const float* bias, bool relu, float* y);

}  // namespace rls::kernels::internal
