// The AVX-512 blocked GEMM's epilogue (gemm_avx512.cc), in exactly the reference's order, as the
// small direct path's (gemm_small_loops.h: small_finish) is. Include only
// from files compiled with RLS_AVX512_FLAGS; the helpers have internal linkage so no other ISA's
// object can end up with these symbols.
#pragma once

#include <immintrin.h>

#include "kernels/gemm_blocked.h"

namespace rls::kernels::internal {
namespace {

// Lanes [0, count) of a 16-lane mask, count in [0, 16].
inline __mmask16 lanes(int count) {
  return static_cast<__mmask16>((1u << count) - 1u);
}

// One vector of C through the epilogue, in the reference's order: alpha * acc + beta * C, + bias,
// ReLU, mask. `m` selects the lanes that exist in C.
inline void finish_vector(__m512 v, float* cp, const float* bias_p, const float* mask_p,
                          __mmask16 m, const TileEpilogue& e) {
  const __m512 zero = _mm512_setzero_ps();
  // 1 * v is v exactly, and the tiny GEMMs are bound by this epilogue's FP and store ops.
  if (e.alpha != 1.0f) v = _mm512_mul_ps(_mm512_set1_ps(e.alpha), v);
  if (e.load_c) v = _mm512_fmadd_ps(_mm512_set1_ps(e.beta), _mm512_maskz_loadu_ps(m, cp), v);
  if (e.last) {
    if (bias_p != nullptr) v = _mm512_add_ps(v, _mm512_maskz_loadu_ps(m, bias_p));
    // max(v, 0) returns the second operand for NaN, as the reference's v > 0 ? v : 0 does.
    if (e.relu) v = _mm512_max_ps(v, zero);
    if (mask_p != nullptr) {
      const __mmask16 keep = _mm512_cmp_ps_mask(_mm512_maskz_loadu_ps(m, mask_p), zero, _CMP_GT_OQ);
      v = _mm512_maskz_mov_ps(keep, v);
    }
  }
  _mm512_mask_storeu_ps(cp, m, v);
}

}  // namespace
}  // namespace rls::kernels::internal
