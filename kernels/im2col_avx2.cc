// im2col/col2im with AVX2 moves: im2col_loops.h over VecRuns<VecAvx2>, 8-float vectors and a
// masked tail (conv1's kernel row is one vector, conv2's and conv3's whole vectors).
// Compiled with -mavx2 -mfma (this file only); reached only after cpuid said so.
#include "kernels/im2col_internal.h"
#include "kernels/im2col_loops.h"
#include "kernels/simd_avx2.h"

namespace rls::kernels::internal {

void f32_im2col_avx2(const Conv2dShape& s, const float* input, int row_begin, int row_end,
                     int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_loops<VecRuns<VecAvx2>>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_im2col_u8_avx2(const Conv2dShape& s, const U8Planes& input, int row_begin, int row_end,
                        int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_u8_loops<VecRuns<VecAvx2>>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_col2im_add_avx2(const Conv2dShape& s, const float* cols, int row_begin, int row_end,
                         float* grad_input) {
  col2im_add_loops<VecRuns<VecAvx2>>(s, cols, row_begin, row_end, grad_input);
}

}  // namespace rls::kernels::internal
