// int16 x int8 GEMV for the int16-activation layers, AVX-512 with VNNI (compiled with the AVX-512
// flags and -mavx512vnni; chosen only when cpuid reports AVX512_VNNI): four weight rows against
// one 32-value block of x, each int8 block widened to int16 (vpmovsxbw) and multiplied in pairs
// and accumulated into int32 in one instruction (vpdpwssd, the wrapping form, like the
// reference's sums). The ragged end of k is a masked load, so every k runs the same code.
#include <immintrin.h>

#include "kernels/direct_s16_internal.h"

namespace rls::kernels::internal {
namespace {

inline __m512i widen32(const int8_t* w) {
  return _mm512_cvtepi8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(w)));
}
inline __m512i widen32_masked(__mmask32 m, const int8_t* w) {
  return _mm512_cvtepi8_epi16(_mm256_maskz_loadu_epi8(m, w));
}

}  // namespace

void s16s8_gemv_avx512_vnni(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum) {
  const int full = k / 32 * 32;
  const __mmask32 rest = static_cast<__mmask32>((uint64_t{1} << (k - full)) - 1);
  const __m512i x_rest = _mm512_maskz_loadu_epi16(rest, x + full);
  int r = 0;
  for (; r + 4 <= rows; r += 4) {
    const int8_t* w0 = w + static_cast<size_t>(r) * k;
    const int8_t* w1 = w0 + k;
    const int8_t* w2 = w1 + k;
    const int8_t* w3 = w2 + k;
    __m512i a0 = _mm512_setzero_si512(), a1 = a0, a2 = a0, a3 = a0;
    for (int p = 0; p < full; p += 32) {
      const __m512i xv = _mm512_loadu_si512(x + p);
      a0 = _mm512_dpwssd_epi32(a0, xv, widen32(w0 + p));
      a1 = _mm512_dpwssd_epi32(a1, xv, widen32(w1 + p));
      a2 = _mm512_dpwssd_epi32(a2, xv, widen32(w2 + p));
      a3 = _mm512_dpwssd_epi32(a3, xv, widen32(w3 + p));
    }
    if (rest != 0) {
      a0 = _mm512_dpwssd_epi32(a0, x_rest, widen32_masked(rest, w0 + full));
      a1 = _mm512_dpwssd_epi32(a1, x_rest, widen32_masked(rest, w1 + full));
      a2 = _mm512_dpwssd_epi32(a2, x_rest, widen32_masked(rest, w2 + full));
      a3 = _mm512_dpwssd_epi32(a3, x_rest, widen32_masked(rest, w3 + full));
    }
    // Four rows reduced together: 16 lanes each -> one int32 per row (wrapping adds).
    const __m512i s01 = _mm512_add_epi32(_mm512_unpacklo_epi32(a0, a1),
                                         _mm512_unpackhi_epi32(a0, a1));  // r0 r1 r0 r1 ...
    const __m512i s23 =
        _mm512_add_epi32(_mm512_unpacklo_epi32(a2, a3), _mm512_unpackhi_epi32(a2, a3));
    const __m512i s = _mm512_add_epi32(_mm512_unpacklo_epi64(s01, s23),
                                       _mm512_unpackhi_epi64(s01, s23));  // r0 r1 r2 r3 x4
    const __m256i h = _mm256_add_epi32(_mm512_castsi512_si256(s), _mm512_extracti64x4_epi64(s, 1));
    const __m128i q = _mm_add_epi32(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(sum + r), q);
  }
  for (; r < rows; ++r) {
    const int8_t* wr = w + static_cast<size_t>(r) * k;
    __m512i a = _mm512_setzero_si512();
    for (int p = 0; p < full; p += 32)
      a = _mm512_dpwssd_epi32(a, _mm512_loadu_si512(x + p), widen32(wr + p));
    if (rest != 0) a = _mm512_dpwssd_epi32(a, x_rest, widen32_masked(rest, wr + full));
    sum[r] = _mm512_reduce_add_epi32(a);
  }
}

}  // namespace rls::kernels::internal
