// The int8 reference: the definition of right for every faster path, and the portable path that
// firmware runs. Integer sums are exact, so a faster path must match these to the last bit.
#include "kernels/gemm_s8.h"

namespace rls::kernels {

int32_t u8s8_dot(const uint8_t* a, const int8_t* b, int k) {
  // Four independent partial sums: a compiler can keep them in registers or vector lanes, and a
  // Cortex-M DSP build can pair them into SMLAD (two 16-bit multiply-accumulates per cycle).
  int32_t s0 = 0;
  int32_t s1 = 0;
  int32_t s2 = 0;
  int32_t s3 = 0;
  int p = 0;
  for (; p + 4 <= k; p += 4) {
    s0 += static_cast<int32_t>(a[p]) * b[p];
    s1 += static_cast<int32_t>(a[p + 1]) * b[p + 1];
    s2 += static_cast<int32_t>(a[p + 2]) * b[p + 2];
    s3 += static_cast<int32_t>(a[p + 3]) * b[p + 3];
  }
  for (; p < k; ++p)
    s0 += static_cast<int32_t>(a[p]) * b[p];
  return (s0 + s1) + (s2 + s3);
}

Status s8_gemm_scalar(const S8GemmShape& shape, const uint8_t* a, float a_scale, const int8_t* b,
                      const float* b_scales, const float* bias, bool relu, float* c) {
  RLS_RETURN_IF_ERROR(s8_gemm_validate(shape, a, b, b_scales, c));
  for (int i = 0; i < shape.m; ++i) {
    const uint8_t* row = a + static_cast<size_t>(i) * shape.lda;
    float* out = c + static_cast<size_t>(i) * shape.ldc;
    for (int j = 0; j < shape.n; ++j) {
      const int32_t sum = u8s8_dot(row, b + static_cast<size_t>(j) * shape.ldb, shape.k);
      float v = static_cast<float>(sum) * (a_scale * b_scales[j]);
      if (bias != nullptr) v += bias[j];
      if (relu && !(v > 0)) v = 0;
      out[j] = v;
    }
  }
  return Status::Ok();
}

}  // namespace rls::kernels
