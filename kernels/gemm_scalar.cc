// The reference GEMM: one dot product per element, accumulated in k order in float. It is also the
// production path where no SIMD path exists (Cortex-M), so it stays in float rather than double.
#include "kernels/gemm.h"
#include "kernels/gemm_internal.h"

namespace rls::kernels {
namespace internal {

void f32_gemm_scalar_block(const GemmShape& s, const float* a, const float* b, float* c,
                           const GemmEpilogue& epilogue) {
  // Strides of op(A) and op(B) so one loop serves all four transpose combinations.
  const ptrdiff_t a_row = s.trans_a ? 1 : s.lda;
  const ptrdiff_t a_k = s.trans_a ? s.lda : 1;
  const ptrdiff_t b_k = s.trans_b ? 1 : s.ldb;
  const ptrdiff_t b_col = s.trans_b ? s.ldb : 1;
  for (int i = 0; i < s.m; ++i) {
    for (int j = 0; j < s.n; ++j) {
      const float* ap = a + i * a_row;
      const float* bp = b + j * b_col;
      float acc = 0.0f;
      for (int p = 0; p < s.k; ++p)
        acc += ap[p * a_k] * bp[p * b_k];
      float* cp = c + static_cast<ptrdiff_t>(i) * s.ldc + j;
      // beta == 0 must not read C: it may hold NaN or uninitialised memory.
      float v = s.alpha * acc;
      if (s.beta != 0.0f) v += s.beta * *cp;
      if (epilogue.bias != nullptr) v += epilogue.bias[j];
      if (epilogue.relu) v = v > 0.0f ? v : 0.0f;
      if (epilogue.relu_mask != nullptr) {
        if (!(epilogue.relu_mask[static_cast<ptrdiff_t>(i) * epilogue.ldm + j] > 0.0f)) v = 0.0f;
      }
      *cp = v;
    }
  }
}

}  // namespace internal

Status f32_gemm_scalar(const GemmShape& shape, const float* a, const float* b, float* c,
                       const GemmEpilogue& epilogue) {
  RLS_RETURN_IF_ERROR(f32_gemm_validate(shape, a, b, c));
  RLS_RETURN_IF_ERROR(internal::f32_gemm_validate_epilogue(shape, c, epilogue));
  internal::f32_gemm_scalar_block(shape, a, b, c, epilogue);
  return Status::Ok();
}

}  // namespace rls::kernels
