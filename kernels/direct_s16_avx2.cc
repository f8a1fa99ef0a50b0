// int16 x int8 GEMV for the int16-activation layers, AVX2 (compiled with -mavx2 -mfma): the step
// of direct_s16_loops.h over one 16-value block of x, each int8 block widened to int16
// (vpmovsxbw) and multiplied in pairs into int32 (vpmaddwd: |x| <= 32767 and |w| <= 127 cannot
// reach its one overflow case). The ragged end of k is left to the plain loop.
#include <immintrin.h>

#include "kernels/direct_s16_internal.h"
#include "kernels/direct_s16_loops.h"

namespace rls::kernels::internal {
namespace {

struct Avx2Step : S16s8PlainTail<Avx2Step> {
  using Acc = __m256i;
  using X = __m256i;
  static constexpr int kBlock = 16;

  using S16s8PlainTail::S16s8PlainTail;

  static Acc zero() { return _mm256_setzero_si256(); }
  static X load_x(const int16_t* x) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(x));
  }
  static Acc mac(Acc acc, X xv, const int8_t* w) {
    const __m256i wv = _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(w)));
    return _mm256_add_epi32(acc, _mm256_madd_epi16(xv, wv));
  }
  static uint32_t reduce(Acc v, const int8_t*) {
    __m128i s = _mm_add_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0x4E));
    s = _mm_add_epi32(s, _mm_shuffle_epi32(s, 0xB1));
    return static_cast<uint32_t>(_mm_cvtsi128_si32(s));
  }
};

}  // namespace

void s16s8_gemv_avx2(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum) {
  s16s8_gemv_loops<Avx2Step>(rows, k, x, w, sum);
}

}  // namespace rls::kernels::internal
