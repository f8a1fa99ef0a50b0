// The AVX-512 vector type of the shape-generic loops: 16 float lanes, the members of
// simd_avx2.h's VecAvx2 (see there), partial operations by mask register.
// Include only from files compiled with RLS_AVX512_FLAGS: the type has internal linkage, so no
// other ISA's object can end up with these symbols.
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

namespace rls::kernels::internal {
namespace {

struct VecAvx512 {
  using Reg = __m512;
  static constexpr int kLanes = 16;
  static constexpr const char* kName = "avx512";

  static Reg zero() { return _mm512_setzero_ps(); }
  static Reg set1(float x) { return _mm512_set1_ps(x); }
  static Reg load(const float* p) { return _mm512_loadu_ps(p); }
  static void store(float* p, Reg v) { _mm512_storeu_ps(p, v); }
  static Reg load_partial(const float* p, int n) { return _mm512_maskz_loadu_ps(mask(n), p); }
  static void store_partial(float* p, Reg v, int n) { _mm512_mask_storeu_ps(p, mask(n), v); }
  static Reg from_u8(const uint8_t* p) {
    const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    return _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(bytes));
  }
  static Reg from_u8_partial(const uint8_t* p, int n) {
    const __m128i bytes = _mm_maskz_loadu_epi8(mask(n), p);
    return _mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(bytes));
  }
  static void prefetch(const float* p) {
    _mm_prefetch(reinterpret_cast<const char*>(p), _MM_HINT_T0);
  }

  static Reg add(Reg a, Reg b) { return _mm512_add_ps(a, b); }
  static Reg sub(Reg a, Reg b) { return _mm512_sub_ps(a, b); }
  static Reg mul(Reg a, Reg b) { return _mm512_mul_ps(a, b); }
  static Reg div(Reg a, Reg b) { return _mm512_div_ps(a, b); }
  static Reg sqrt(Reg a) { return _mm512_sqrt_ps(a); }
  static Reg fma(Reg a, Reg b, Reg c) { return _mm512_fmadd_ps(a, b, c); }
  static Reg relu(Reg v) { return _mm512_max_ps(v, _mm512_setzero_ps()); }
  static Reg keep_where_positive(Reg m, Reg v) {
    return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(m, _mm512_setzero_ps(), _CMP_GT_OQ), v);
  }
  static float reduce_add(Reg v) { return _mm512_reduce_add_ps(v); }

 private:
  static __mmask16 mask(int n) { return static_cast<__mmask16>((1u << n) - 1u); }

  // Members gemm_small_loops.h added.
 public:
  // Lane i = the sum of the lanes of v[i], for v[0 .. kLanes): pairs interleaved and added four
  // times (within 64-bit pairs, 128-bit lanes, then across lanes twice), 45 ops instead of 16
  // reductions.
  static Reg reduce_add_each(const Reg* v) {
    __m512 t[8];
    for (int i = 0; i < 8; ++i) {
      t[i] = _mm512_add_ps(_mm512_unpacklo_ps(v[2 * i], v[2 * i + 1]),
                           _mm512_unpackhi_ps(v[2 * i], v[2 * i + 1]));
    }
    __m512 u[4];
    for (int i = 0; i < 4; ++i) {
      u[i] = _mm512_add_ps(_mm512_shuffle_ps(t[2 * i], t[2 * i + 1], 0x44),
                           _mm512_shuffle_ps(t[2 * i], t[2 * i + 1], 0xEE));
    }
    __m512 w[2];
    for (int i = 0; i < 2; ++i) {
      w[i] = _mm512_add_ps(_mm512_shuffle_f32x4(u[2 * i], u[2 * i + 1], 0x44),
                           _mm512_shuffle_f32x4(u[2 * i], u[2 * i + 1], 0xEE));
    }
    return _mm512_add_ps(_mm512_shuffle_f32x4(w[0], w[1], 0x88),
                         _mm512_shuffle_f32x4(w[0], w[1], 0xDD));
  }
};

}  // namespace
}  // namespace rls::kernels::internal
