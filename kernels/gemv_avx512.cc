// AVX-512 matrix-vector product: four rows of W at a time against one 16-float slice of x, two
// slices in flight (8 accumulators, enough to cover the FMA latency), then one horizontal sum per
// row. Bound by reading W (fc1: 6.4 MB), which streams through once.
// Compiled with the AVX-512 flags (this file only); reached only after cpuid said so.
#include <immintrin.h>

#include <cstddef>

#include "kernels/gemv_internal.h"

namespace rls::kernels::internal {
namespace {

inline float finish(float sum, const float* bias, int j, bool relu) {
  if (bias != nullptr) sum += bias[j];
  return relu && !(sum > 0.0f) ? 0.0f : sum;
}

// Rows j0 .. j0 + kRows - 1.
template <int kRows>
void rows_block(int j0, int k, int ldw, const float* w, const float* x, const float* bias,
                bool relu, float* y) {
  __m512 acc[kRows][2];
  const float* row[kRows];
  for (int r = 0; r < kRows; ++r) {
    acc[r][0] = _mm512_setzero_ps();
    acc[r][1] = _mm512_setzero_ps();
    row[r] = w + static_cast<ptrdiff_t>(j0 + r) * ldw;
  }
  int p = 0;
  for (; p + 32 <= k; p += 32) {
    const __m512 x0 = _mm512_loadu_ps(x + p);
    const __m512 x1 = _mm512_loadu_ps(x + p + 16);
    for (int r = 0; r < kRows; ++r) {
      acc[r][0] = _mm512_fmadd_ps(_mm512_loadu_ps(row[r] + p), x0, acc[r][0]);
      acc[r][1] = _mm512_fmadd_ps(_mm512_loadu_ps(row[r] + p + 16), x1, acc[r][1]);
    }
  }
  for (; p < k; p += 16) {
    const __mmask16 m =
        k - p >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << (k - p)) - 1);
    const __m512 xv = _mm512_maskz_loadu_ps(m, x + p);
    for (int r = 0; r < kRows; ++r)
      acc[r][0] = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, row[r] + p), xv, acc[r][0]);
  }
  for (int r = 0; r < kRows; ++r) {
    const float sum = _mm512_reduce_add_ps(_mm512_add_ps(acc[r][0], acc[r][1]));
    y[j0 + r] = finish(sum, bias, j0 + r, relu);
  }
}

}  // namespace

void f32_gemv_rows_avx512(int row_begin, int row_end, int k, int ldw, const float* w,
                          const float* x, const float* bias, bool relu, float* y) {
  int j = row_begin;
  for (; j + 4 <= row_end; j += 4)
    rows_block<4>(j, k, ldw, w, x, bias, relu, y);
  for (; j < row_end; ++j)
    rows_block<1>(j, k, ldw, w, x, bias, relu, y);
}

}  // namespace rls::kernels::internal
