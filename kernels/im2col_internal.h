// What im2col.cc dispatches to on each instruction set. Not part of the public API; only the
// files of kernels/ include it. Each moves and adds exactly what the baseline loops do, in the
// same order, so results are bit-identical across paths.
#pragma once

#include <cstddef>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {

void f32_im2col_avx512(const Conv2dShape& shape, const float* input, int row_begin, int row_end,
                       int col_begin, int col_end, float* out, ptrdiff_t ldo);
void f32_col2im_add_avx512(const Conv2dShape& shape, const float* cols, int row_begin, int row_end,
                           float* grad_input);

}  // namespace rls::kernels::internal
