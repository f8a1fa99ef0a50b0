// Built with -mavx512f (this file only). Twenty-four accumulators: FMA latency (4 cycles on Zen 5
// and Intel) times two 512-bit FMA pipes needs at least 8 independent chains in flight; 24 leave
// margin for a longer latency and, with the 2 operands, still fit the 32 zmm registers. Named
// variables, not an array: GCC keeps an array of vectors in memory.
#include <immintrin.h>

#include "tools/bench/fma_peak.h"

namespace rls::tools::bench {

uint64_t fma_loop_avx512(int64_t iterations, float* sink) {
  const __m512 x = _mm512_set1_ps(0.999999f);
  const __m512 y = _mm512_set1_ps(1e-7f);
  __m512 a0 = _mm512_set1_ps(1.00f), a1 = _mm512_set1_ps(1.05f), a2 = _mm512_set1_ps(1.10f);
  __m512 a3 = _mm512_set1_ps(1.15f), a4 = _mm512_set1_ps(1.20f), a5 = _mm512_set1_ps(1.25f);
  __m512 a6 = _mm512_set1_ps(1.30f), a7 = _mm512_set1_ps(1.35f), a8 = _mm512_set1_ps(1.40f);
  __m512 a9 = _mm512_set1_ps(1.45f), a10 = _mm512_set1_ps(1.50f), a11 = _mm512_set1_ps(1.55f);
  __m512 a12 = _mm512_set1_ps(1.60f), a13 = _mm512_set1_ps(1.65f), a14 = _mm512_set1_ps(1.70f);
  __m512 a15 = _mm512_set1_ps(1.75f), a16 = _mm512_set1_ps(1.80f), a17 = _mm512_set1_ps(1.85f);
  __m512 a18 = _mm512_set1_ps(1.90f), a19 = _mm512_set1_ps(1.95f), a20 = _mm512_set1_ps(2.00f);
  __m512 a21 = _mm512_set1_ps(2.05f), a22 = _mm512_set1_ps(2.10f), a23 = _mm512_set1_ps(2.15f);
  for (int64_t i = 0; i < iterations; ++i) {
    a0 = _mm512_fmadd_ps(a0, x, y);
    a1 = _mm512_fmadd_ps(a1, x, y);
    a2 = _mm512_fmadd_ps(a2, x, y);
    a3 = _mm512_fmadd_ps(a3, x, y);
    a4 = _mm512_fmadd_ps(a4, x, y);
    a5 = _mm512_fmadd_ps(a5, x, y);
    a6 = _mm512_fmadd_ps(a6, x, y);
    a7 = _mm512_fmadd_ps(a7, x, y);
    a8 = _mm512_fmadd_ps(a8, x, y);
    a9 = _mm512_fmadd_ps(a9, x, y);
    a10 = _mm512_fmadd_ps(a10, x, y);
    a11 = _mm512_fmadd_ps(a11, x, y);
    a12 = _mm512_fmadd_ps(a12, x, y);
    a13 = _mm512_fmadd_ps(a13, x, y);
    a14 = _mm512_fmadd_ps(a14, x, y);
    a15 = _mm512_fmadd_ps(a15, x, y);
    a16 = _mm512_fmadd_ps(a16, x, y);
    a17 = _mm512_fmadd_ps(a17, x, y);
    a18 = _mm512_fmadd_ps(a18, x, y);
    a19 = _mm512_fmadd_ps(a19, x, y);
    a20 = _mm512_fmadd_ps(a20, x, y);
    a21 = _mm512_fmadd_ps(a21, x, y);
    a22 = _mm512_fmadd_ps(a22, x, y);
    a23 = _mm512_fmadd_ps(a23, x, y);
  }
  __m512 sum = _mm512_setzero_ps();
  sum = _mm512_add_ps(sum, _mm512_add_ps(a0, a1));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a2, a3));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a4, a5));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a6, a7));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a8, a9));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a10, a11));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a12, a13));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a14, a15));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a16, a17));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a18, a19));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a20, a21));
  sum = _mm512_add_ps(sum, _mm512_add_ps(a22, a23));
  float lanes[16];
  _mm512_storeu_ps(lanes, sum);
  *sink = lanes[0] + lanes[15];
  static_assert(kFmaChainsAvx512 == 24, "one accumulator per chain above");
  return static_cast<uint64_t>(iterations) * kFmaChainsAvx512 * 16 * 2;
}

}  // namespace rls::tools::bench
