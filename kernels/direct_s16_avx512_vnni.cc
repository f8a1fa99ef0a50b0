// int16 x int8 GEMV for the int16-activation layers, AVX-512 with VNNI (compiled with the AVX-512
// flags and -mavx512vnni; chosen only when cpuid reports AVX512_VNNI): the step of
// direct_s16_loops.h over one 32-value block of x, each int8 block widened to int16 (vpmovsxbw)
// and multiplied in pairs and accumulated into int32 in one instruction (vpdpwssd, the wrapping
// form, like the reference's sums). The ragged end of k is a masked block in the reduction, so
// every k runs the same code and the plain loop has nothing left.
#include <immintrin.h>

#include "kernels/direct_s16_internal.h"
#include "kernels/direct_s16_loops.h"

namespace rls::kernels::internal {
namespace {

inline __m512i widen32(const int8_t* w) {
  return _mm512_cvtepi8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(w)));
}

class VnniStep {
 public:
  using Acc = __m512i;
  using X = __m512i;
  static constexpr int kBlock = 32;

  VnniStep(int k, int full, const int16_t* x)
      : full_(full),
        rest_(static_cast<__mmask32>((uint64_t{1} << (k - full)) - 1)),
        x_rest_(_mm512_maskz_loadu_epi16(rest_, x + full)) {}
  static int tail_from(int, int k) { return k; }

  static Acc zero() { return _mm512_setzero_si512(); }
  static X load_x(const int16_t* x) { return _mm512_loadu_si512(x); }
  static Acc mac(Acc acc, X xv, const int8_t* w) {
    return _mm512_dpwssd_epi32(acc, xv, widen32(w));
  }

  uint32_t reduce(Acc a, const int8_t* w) const {
    return static_cast<uint32_t>(_mm512_reduce_add_epi32(rest(a, w)));
  }
  // Four rows reduced together: 16 lanes each -> one int32 per row (wrapping adds).
  void reduce4(const Acc (&acc)[4], const int8_t* const (&w)[4], uint32_t (&out)[4]) const {
    const __m512i a0 = rest(acc[0], w[0]), a1 = rest(acc[1], w[1]);
    const __m512i a2 = rest(acc[2], w[2]), a3 = rest(acc[3], w[3]);
    const __m512i s01 = _mm512_add_epi32(_mm512_unpacklo_epi32(a0, a1),
                                         _mm512_unpackhi_epi32(a0, a1));  // r0 r1 r0 r1 ...
    const __m512i s23 =
        _mm512_add_epi32(_mm512_unpacklo_epi32(a2, a3), _mm512_unpackhi_epi32(a2, a3));
    const __m512i s = _mm512_add_epi32(_mm512_unpacklo_epi64(s01, s23),
                                       _mm512_unpackhi_epi64(s01, s23));  // r0 r1 r2 r3 x4
    const __m256i h = _mm256_add_epi32(_mm512_castsi512_si256(s), _mm512_extracti64x4_epi64(s, 1));
    const __m128i q = _mm_add_epi32(_mm256_castsi256_si128(h), _mm256_extracti128_si256(h, 1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), q);
  }

 private:
  // The ragged end [full, k) of a row: zero-masked loads, so the lanes past k add nothing.
  Acc rest(Acc a, const int8_t* w) const {
    if (rest_ == 0) return a;
    return _mm512_dpwssd_epi32(a, x_rest_,
                               _mm512_cvtepi8_epi16(_mm256_maskz_loadu_epi8(rest_, w + full_)));
  }

  int full_;
  __mmask32 rest_;
  __m512i x_rest_;
};

}  // namespace

void s16s8_gemv_avx512_vnni(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum) {
  s16s8_gemv_loops<VnniStep>(rows, k, x, w, sum);
}

}  // namespace rls::kernels::internal
