// The layout change between NHWC activations and the GEMM view of a convolution: row
// (b*out_h + oy)*out_w + ox holds the patch under output pixel (oy, ox) of image b, ordered
// [ky][kx][ic] like the weights, zeros where the patch hangs over the padding.
// Internal to kernels/.
#pragma once

#include <cstddef>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {

// Writes columns [col_begin, col_end) of im2col rows [row_begin, row_end) to out (row-major,
// leading dimension ldo >= col_end - col_begin). A column range lets each worker of the backward
// filter pass build only the columns of the weight gradient it owns.
void f32_im2col(const Conv2dShape& shape, const float* input, int row_begin, int row_end,
                int col_begin, int col_end, float* out, ptrdiff_t ldo);
// The same rows and columns read from uint8 planes (U8Planes, conv2d.h): each element is the
// float f32_from_u8_stacks gives it, so the output is f32_im2col's of the converted input, bit
// for bit.
void f32_im2col_u8(const Conv2dShape& shape, const U8Planes& input, int row_begin, int row_end,
                   int col_begin, int col_end, float* out, ptrdiff_t ldo);

// Adds im2col rows [row_begin, row_end) (cols holds them, patch() floats per row) into
// grad_input. Rows are added in increasing order, so the sum each input element receives does not
// depend on how the rows are chunked, provided chunks are added in order.
void f32_col2im_add(const Conv2dShape& shape, const float* cols, int row_begin, int row_end,
                    float* grad_input);

}  // namespace rls::kernels::internal
