// AVX-512 matrix-vector product: one row of W at a time against 32-float slices of x (two
// accumulators, one per 16-float half), then one horizontal sum per row. Bound by reading W
// (fc1: 6.4 MB from L3), so the order of the reads is what matters: walking one row at a time
// reads W as a single linear stream, and a software prefetch 4 KB ahead keeps it coming. Four
// rows at a time (four streams 12.5 KB apart) ran at 100 us for fc1 against 85 us this way. Each
// row's sum is formed the same way in any row grouping, so the grouping changes no bits.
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

// How far ahead of the read the prefetch runs, in floats: 4 KB (measured 512..2048 on Zen 5).
constexpr int kPrefetchAhead = 1024;

float row_dot(const float* row, const float* x, int k) {
  __m512 acc0 = _mm512_setzero_ps();
  __m512 acc1 = _mm512_setzero_ps();
  int p = 0;
  for (; p + 32 <= k; p += 32) {
    // Prefetches never fault, so running past the end of W is harmless.
    _mm_prefetch(reinterpret_cast<const char*>(row + p + kPrefetchAhead), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(row + p + kPrefetchAhead + 16), _MM_HINT_T0);
    acc0 = _mm512_fmadd_ps(_mm512_loadu_ps(row + p), _mm512_loadu_ps(x + p), acc0);
    acc1 = _mm512_fmadd_ps(_mm512_loadu_ps(row + p + 16), _mm512_loadu_ps(x + p + 16), acc1);
  }
  for (; p < k; p += 16) {
    const __mmask16 m =
        k - p >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << (k - p)) - 1);
    acc0 =
        _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, row + p), _mm512_maskz_loadu_ps(m, x + p), acc0);
  }
  return _mm512_reduce_add_ps(_mm512_add_ps(acc0, acc1));
}

}  // namespace

void f32_gemv_rows_avx512(int row_begin, int row_end, int k, int ldw, const float* w,
                          const float* x, const float* bias, bool relu, float* y) {
  for (int j = row_begin; j < row_end; ++j)
    y[j] = finish(row_dot(w + static_cast<ptrdiff_t>(j) * ldw, x, k), bias, j, relu);
}

}  // namespace rls::kernels::internal
