// The AVX2+FMA vector type the shape-generic loops (elementwise_loops.h, gemv_loops.h,
// im2col_loops.h, gemm_small_loops.h) are written over: 8 float lanes. Every ISA's type has the
// same members (simd_avx512.h: 16 lanes, simd_neon.h: 4), so an algorithm is written once and
// each ISA's own file instantiates it. `partial` operations touch lanes [0, n) only, n in
// [0, kLanes]: loads give 0 in the other lanes, stores leave memory past n alone, and neither
// reads or writes beyond it (tails of rows that end at a page edge).
// Include only from files compiled with -mavx2 -mfma: the type has internal linkage, so no
// other ISA's object can end up with these symbols.
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

namespace rls::kernels::internal {
namespace {

struct VecAvx2 {
  using Reg = __m256;
  static constexpr int kLanes = 8;
  static constexpr const char* kName = "avx2";

  static Reg zero() { return _mm256_setzero_ps(); }
  static Reg set1(float x) { return _mm256_set1_ps(x); }
  static Reg load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, Reg v) { _mm256_storeu_ps(p, v); }
  static Reg load_partial(const float* p, int n) { return _mm256_maskload_ps(p, mask(n)); }
  static void store_partial(float* p, Reg v, int n) { _mm256_maskstore_ps(p, mask(n), v); }
  // kLanes bytes, widened and converted exactly.
  static Reg from_u8(const uint8_t* p) {
    const __m128i bytes = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(p));
    return _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(bytes));
  }
  static Reg from_u8_partial(const uint8_t* p, int n) {
    alignas(8) uint8_t tmp[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int i = 0; i < n; ++i)
      tmp[i] = p[i];
    return from_u8(tmp);
  }
  static void prefetch(const float* p) {
    _mm_prefetch(reinterpret_cast<const char*>(p), _MM_HINT_T0);
  }

  static Reg add(Reg a, Reg b) { return _mm256_add_ps(a, b); }
  static Reg sub(Reg a, Reg b) { return _mm256_sub_ps(a, b); }
  static Reg mul(Reg a, Reg b) { return _mm256_mul_ps(a, b); }
  static Reg div(Reg a, Reg b) { return _mm256_div_ps(a, b); }
  static Reg sqrt(Reg a) { return _mm256_sqrt_ps(a); }
  // a * b + c, rounded once.
  static Reg fma(Reg a, Reg b, Reg c) { return _mm256_fmadd_ps(a, b, c); }
  // max(v, 0): 0 for NaN, as the references' `v > 0 ? v : 0`.
  static Reg relu(Reg v) { return _mm256_max_ps(v, _mm256_setzero_ps()); }
  // v where m > 0, else +0 (the ReLU mask of a backward pass; NaN in m gives 0).
  static Reg keep_where_positive(Reg m, Reg v) {
    return _mm256_and_ps(v, _mm256_cmp_ps(m, _mm256_setzero_ps(), _CMP_GT_OQ));
  }
  // The sum of the lanes: (0+4, 1+5, 2+6, 3+7), then pairs, then the last two.
  static float reduce_add(Reg v) {
    __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    s = _mm_add_ps(s, _mm_movehl_ps(s, s));
    s = _mm_add_ss(s, _mm_movehdup_ps(s));
    return _mm_cvtss_f32(s);
  }

 private:
  // Lanes [0, n) set.
  static __m256i mask(int n) {
    alignas(32) static const int32_t kBits[16] = {-1, -1, -1, -1, -1, -1, -1, -1,
                                                  0,  0,  0,  0,  0,  0,  0,  0};
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kBits + 8 - n));
  }

  // Members gemm_small_loops.h added.
 public:
  // Lane i = the sum of the lanes of v[i], for v[0 .. kLanes): the dot tile's accumulators
  // reduced together by a transposing add tree, 9 instructions instead of kLanes reductions.
  static Reg reduce_add_each(const Reg* v) {
    // [x0+x1, x2+x3, y0+y1, y2+y3 | the same of lanes 4-7], x = v[2i], y = v[2i + 1].
    const __m256 t0 = _mm256_hadd_ps(v[0], v[1]);
    const __m256 t1 = _mm256_hadd_ps(v[2], v[3]);
    const __m256 t2 = _mm256_hadd_ps(v[4], v[5]);
    const __m256 t3 = _mm256_hadd_ps(v[6], v[7]);
    // [sums of lanes 0-3 of v[0..3] | of lanes 4-7], likewise v[4..7].
    const __m256 u0 = _mm256_hadd_ps(t0, t1);
    const __m256 u1 = _mm256_hadd_ps(t2, t3);
    return _mm256_add_ps(_mm256_permute2f128_ps(u0, u1, 0x20),
                         _mm256_permute2f128_ps(u0, u1, 0x31));
  }
};

}  // namespace
}  // namespace rls::kernels::internal
