// im2col/col2im with AVX-512 moves: im2col_loops.h over VecRuns<VecAvx512>, 16-float vectors and
// one masked vector for the tail (conv1's 8-float kernel row is a masked vector).
// Compiled with the AVX-512 flags (this file only); reached only after cpuid said so.
#include "kernels/im2col_internal.h"
#include "kernels/im2col_loops.h"
#include "kernels/simd_avx512.h"

namespace rls::kernels::internal {

void f32_im2col_avx512(const Conv2dShape& s, const float* input, int row_begin, int row_end,
                       int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_loops<VecRuns<VecAvx512>>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_im2col_u8_avx512(const Conv2dShape& s, const U8Planes& input, int row_begin, int row_end,
                          int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_u8_loops<VecRuns<VecAvx512>>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_col2im_add_avx512(const Conv2dShape& s, const float* cols, int row_begin, int row_end,
                           float* grad_input) {
  col2im_add_loops<VecRuns<VecAvx512>>(s, cols, row_begin, row_end, grad_input);
}

}  // namespace rls::kernels::internal
