// Argument checks and dispatch for the int8 GEMM. One path today (the scalar reference, which
// compilers vectorise well enough for inference); an AVX2 or SMLAD path slots in here.
#include "kernels/gemm_s8.h"

namespace rls::kernels {

Status s8_gemm_validate(const S8GemmShape& s, const uint8_t* a, const int8_t* b,
                        const float* b_scales, const float* c) {
  if (s.m < 1 || s.n < 1 || s.k < 1 || s.k > kS8GemmMaxK) {
    return Status::Error(StatusCode::kInvalidArgument, "s8_gemm: m %d, n %d (>= 1), k %d (1..%d)",
                         s.m, s.n, s.k, kS8GemmMaxK);
  }
  if (s.lda < s.k || s.ldb < s.k || s.ldc < s.n) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "s8_gemm: lda %d and ldb %d must be >= k %d, ldc %d >= n %d", s.lda, s.ldb,
                         s.k, s.ldc, s.n);
  }
  if (a == nullptr || b == nullptr || b_scales == nullptr || c == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "s8_gemm: null a, b, b_scales or c");
  }
  return Status::Ok();
}

size_t s8_gemm_scratch_bytes(const S8GemmShape&) {
  return 0;
}

Status s8_gemm(const S8GemmShape& shape, const uint8_t* a, float a_scale, const int8_t* b,
               const float* b_scales, const float* bias, bool relu, float* c, void*, size_t) {
  return s8_gemm_scalar(shape, a, a_scale, b, b_scales, bias, relu, c);
}

}  // namespace rls::kernels
