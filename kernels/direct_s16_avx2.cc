// int16 x int8 GEMV for the int16-activation layers, AVX2 (compiled with -mavx2 -mfma): four
// weight rows at a time against one 16-value block of x, each int8 block widened to int16
// (vpmovsxbw) and multiplied in pairs into int32 (vpmaddwd: |x| <= 32767 and |w| <= 127 cannot
// reach its one overflow case). Integer adds wrap like the reference's, so sums are identical.
#include <immintrin.h>

#include "kernels/direct_s16_internal.h"

namespace rls::kernels::internal {
namespace {

inline __m256i widen16(const int8_t* w) {
  return _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(w)));
}

inline uint32_t tail(int from, int k, const int16_t* x, const int8_t* w) {
  uint32_t s = 0;
  for (int p = from; p < k; ++p)
    s += static_cast<uint32_t>(int32_t{x[p]} * int32_t{w[p]});
  return s;
}

inline uint32_t hsum(__m256i v) {
  __m128i s = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4E));
  s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xB1));
  return static_cast<uint32_t>(_mm_cvtsi128_si32(s));
}

}  // namespace

void s16s8_gemv_avx2(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum) {
  const int full = k / 16 * 16;
  int r = 0;
  for (; r + 4 <= rows; r += 4) {
    const int8_t* w0 = w + static_cast<size_t>(r) * k;
    const int8_t* w1 = w0 + k;
    const int8_t* w2 = w1 + k;
    const int8_t* w3 = w2 + k;
    __m256i a0 = _mm256_setzero_si256(), a1 = a0, a2 = a0, a3 = a0;
    for (int p = 0; p < full; p += 16) {
      const __m256i xv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x + p));
      a0 = _mm256_add_epi32(a0, _mm256_madd_epi16(xv, widen16(w0 + p)));
      a1 = _mm256_add_epi32(a1, _mm256_madd_epi16(xv, widen16(w1 + p)));
      a2 = _mm256_add_epi32(a2, _mm256_madd_epi16(xv, widen16(w2 + p)));
      a3 = _mm256_add_epi32(a3, _mm256_madd_epi16(xv, widen16(w3 + p)));
    }
    sum[r] = static_cast<int32_t>(hsum(a0) + tail(full, k, x, w0));
    sum[r + 1] = static_cast<int32_t>(hsum(a1) + tail(full, k, x, w1));
    sum[r + 2] = static_cast<int32_t>(hsum(a2) + tail(full, k, x, w2));
    sum[r + 3] = static_cast<int32_t>(hsum(a3) + tail(full, k, x, w3));
  }
  for (; r < rows; ++r) {
    const int8_t* wr = w + static_cast<size_t>(r) * k;
    __m256i a = _mm256_setzero_si256();
    for (int p = 0; p < full; p += 16) {
      const __m256i xv = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x + p));
      a = _mm256_add_epi32(a, _mm256_madd_epi16(xv, widen16(wr + p)));
    }
    sum[r] = static_cast<int32_t>(hsum(a) + tail(full, k, x, wr));
  }
}

}  // namespace rls::kernels::internal
