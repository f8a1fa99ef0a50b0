// im2col/col2im with NEON moves: im2col_loops.h over VecRuns<VecNeon>, 4-float vectors (the DQN's
// kernel rows are whole vectors; other shapes finish lane by lane).
// Built on aarch64 only, where NEON is part of the baseline.
#include "kernels/im2col_internal.h"
#include "kernels/im2col_loops.h"
#include "kernels/simd_neon.h"

namespace rls::kernels::internal {

void f32_im2col_neon(const Conv2dShape& s, const float* input, int row_begin, int row_end,
                     int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_loops<VecRuns<VecNeon>>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_im2col_u8_neon(const Conv2dShape& s, const U8Planes& input, int row_begin, int row_end,
                        int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_u8_loops<VecRuns<VecNeon>>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_col2im_add_neon(const Conv2dShape& s, const float* cols, int row_begin, int row_end,
                         float* grad_input) {
  col2im_add_loops<VecRuns<VecNeon>>(s, cols, row_begin, row_end, grad_input);
}

}  // namespace rls::kernels::internal
