// im2col/col2im's choice of path (kernel_table.h); the loops are im2col_loops.h's, built once per
// path.
#include "kernels/im2col.h"

#include "kernels/im2col_internal.h"
#include "kernels/kernel_table.h"

namespace rls::kernels::internal {

void f32_im2col(const Conv2dShape& s, const float* input, int row_begin, int row_end, int col_begin,
                int col_end, float* out, ptrdiff_t ldo) {
  kernel_table().im2col.fn(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_im2col_u8(const Conv2dShape& s, const U8Planes& input, int row_begin, int row_end,
                   int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  kernel_table().im2col_u8.fn(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_col2im_add(const Conv2dShape& s, const float* cols, int row_begin, int row_end,
                    float* grad_input) {
  kernel_table().col2im_add.fn(s, cols, row_begin, row_end, grad_input);
}

}  // namespace rls::kernels::internal
