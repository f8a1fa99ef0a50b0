// im2col/col2im's choice of path; the loops are im2col_loops.h's, built once per path.
#include "kernels/im2col.h"

#include "kernels/im2col_internal.h"
#include "kernels/kernel_path.h"

namespace rls::kernels::internal {

void f32_im2col(const Conv2dShape& s, const float* input, int row_begin, int row_end, int col_begin,
                int col_end, float* out, ptrdiff_t ldo) {
  switch (active_kernel_path()) {
#if defined(RLS_HAVE_AVX512_KERNELS)
    case KernelPath::kAvx512:
      return f32_im2col_avx512(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
#endif
#if defined(RLS_HAVE_AVX2_KERNELS)
    case KernelPath::kAvx2Fma:
      return f32_im2col_avx2(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
#endif
#if defined(RLS_HAVE_NEON_KERNELS)
    case KernelPath::kNeon:
      return f32_im2col_neon(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
#endif
    default:
      return f32_im2col_scalar(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
  }
}

void f32_col2im_add(const Conv2dShape& s, const float* cols, int row_begin, int row_end,
                    float* grad_input) {
  switch (active_kernel_path()) {
#if defined(RLS_HAVE_AVX512_KERNELS)
    case KernelPath::kAvx512:
      return f32_col2im_add_avx512(s, cols, row_begin, row_end, grad_input);
#endif
#if defined(RLS_HAVE_AVX2_KERNELS)
    case KernelPath::kAvx2Fma:
      return f32_col2im_add_avx2(s, cols, row_begin, row_end, grad_input);
#endif
#if defined(RLS_HAVE_NEON_KERNELS)
    case KernelPath::kNeon:
      return f32_col2im_add_neon(s, cols, row_begin, row_end, grad_input);
#endif
    default:
      return f32_col2im_add_scalar(s, cols, row_begin, row_end, grad_input);
  }
}

}  // namespace rls::kernels::internal
