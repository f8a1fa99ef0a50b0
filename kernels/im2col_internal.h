// What im2col.cc dispatches to on each instruction set. Not part of the public API; only the
// files of kernels/ (and the tests) include it. Every path's function has the signature of
// f32_im2col / f32_im2col_u8 / f32_col2im_add (im2col.h) and moves, converts and adds exactly
// what the _scalar one does, in the same order, so results are bit-identical across paths. AVX2
// and AVX-512 exist on x86 builds, NEON on aarch64.
#pragma once

#include <cstddef>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {

void f32_im2col_scalar(const Conv2dShape& shape, const float* input, int row_begin, int row_end,
                       int col_begin, int col_end, float* out, ptrdiff_t ldo);
void f32_im2col_avx2(const Conv2dShape& shape, const float* input, int row_begin, int row_end,
                     int col_begin, int col_end, float* out, ptrdiff_t ldo);
void f32_im2col_avx512(const Conv2dShape& shape, const float* input, int row_begin, int row_end,
                       int col_begin, int col_end, float* out, ptrdiff_t ldo);
void f32_im2col_neon(const Conv2dShape& shape, const float* input, int row_begin, int row_end,
                     int col_begin, int col_end, float* out, ptrdiff_t ldo);

void f32_im2col_u8_scalar(const Conv2dShape& shape, const U8Planes& input, int row_begin,
                          int row_end, int col_begin, int col_end, float* out, ptrdiff_t ldo);
void f32_im2col_u8_avx2(const Conv2dShape& shape, const U8Planes& input, int row_begin, int row_end,
                        int col_begin, int col_end, float* out, ptrdiff_t ldo);
void f32_im2col_u8_avx512(const Conv2dShape& shape, const U8Planes& input, int row_begin,
                          int row_end, int col_begin, int col_end, float* out, ptrdiff_t ldo);
void f32_im2col_u8_neon(const Conv2dShape& shape, const U8Planes& input, int row_begin, int row_end,
                        int col_begin, int col_end, float* out, ptrdiff_t ldo);

void f32_col2im_add_scalar(const Conv2dShape& shape, const float* cols, int row_begin, int row_end,
                           float* grad_input);
void f32_col2im_add_avx2(const Conv2dShape& shape, const float* cols, int row_begin, int row_end,
                         float* grad_input);
void f32_col2im_add_avx512(const Conv2dShape& shape, const float* cols, int row_begin, int row_end,
                           float* grad_input);
void f32_col2im_add_neon(const Conv2dShape& shape, const float* cols, int row_begin, int row_end,
                         float* grad_input);

}  // namespace rls::kernels::internal
