// The layout change between NHWC activations and the GEMM view of a convolution: row
// (b*out_h + oy)*out_w + ox holds the patch under output pixel (oy, ox) of image b, ordered
// [ky][kx][ic] like the weights, zeros where the patch hangs over the padding.
// Internal to kernels/.
#pragma once

#include "kernels/conv2d.h"

namespace rls::kernels::internal {

// Writes im2col rows [row_begin, row_end) to cols (row-major, patch() floats per row).
void f32_im2col(const Conv2dShape& shape, const float* input, int row_begin, int row_end,
                float* cols);

// grad_input of images [batch_begin, batch_end) = sum of the column rows that read it
// (overwritten). Rows are added in increasing order, so the result does not depend on how images
// are split.
void f32_col2im(const Conv2dShape& shape, const float* cols, int batch_begin, int batch_end,
                float* grad_input);

}  // namespace rls::kernels::internal
