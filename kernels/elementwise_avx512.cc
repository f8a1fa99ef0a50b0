// AVX-512 versions of the elementwise loops that show in a training step's profile: the frame
// conversion, the ReLU mask, the bias gradients' column sums and centred RMSProp over 1.68 M
// parameters (memory-bound, 7 streams).
// Plain multiplies and adds, correctly rounded sqrt and divide: the scalar loops' bits exactly.
// Compiled with -mavx512f -mavx512bw -mavx512vl (this file only); reached only after cpuid said so.
#include <immintrin.h>

#include "kernels/elementwise_internal.h"

namespace rls::kernels::internal {
namespace {

inline __mmask16 tail_mask(size_t left) {
  return static_cast<__mmask16>((1u << left) - 1u);
}

}  // namespace

void f32_from_u8_avx512(size_t count, const uint8_t* in, float scale, float* out) {
  const __m512 s = _mm512_set1_ps(scale);
  size_t i = 0;
  for (; i + 16 <= count; i += 16) {
    const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i));
    _mm512_storeu_ps(out + i, _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(bytes)), s));
  }
  if (i < count) {
    const __mmask16 m = tail_mask(count - i);
    const __m128i bytes = _mm_maskz_loadu_epi8(m, in + i);
    _mm512_mask_storeu_ps(out + i, m,
                          _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_cvtepu8_epi32(bytes)), s));
  }
}

void f32_relu_backward_avx512(size_t count, const float* output, float* grad) {
  const __m512 zero = _mm512_setzero_ps();
  size_t i = 0;
  for (; i + 16 <= count; i += 16) {
    const __mmask16 keep = _mm512_cmp_ps_mask(_mm512_loadu_ps(output + i), zero, _CMP_GT_OQ);
    _mm512_storeu_ps(grad + i, _mm512_maskz_mov_ps(keep, _mm512_loadu_ps(grad + i)));
  }
  if (i < count) {
    const __mmask16 m = tail_mask(count - i);
    const __mmask16 keep =
        _mm512_mask_cmp_ps_mask(m, _mm512_maskz_loadu_ps(m, output + i), zero, _CMP_GT_OQ);
    _mm512_mask_storeu_ps(grad + i, m,
                          _mm512_maskz_mov_ps(keep, _mm512_maskz_loadu_ps(m, grad + i)));
  }
}

void f32_centred_rmsprop_avx512(size_t count, float lr, float rho, float epsilon, float* p,
                                const float* grad, float* g, float* g2) {
  const __m512 vrho = _mm512_set1_ps(rho);
  const __m512 vone_minus_rho = _mm512_set1_ps(1.0f - rho);
  const __m512 veps = _mm512_set1_ps(epsilon);
  const __m512 vlr = _mm512_set1_ps(lr);
  auto update = [&](size_t i, __mmask16 m) {
    const __m512 d = _mm512_maskz_loadu_ps(m, grad + i);
    const __m512 gi = _mm512_add_ps(_mm512_mul_ps(vrho, _mm512_maskz_loadu_ps(m, g + i)),
                                    _mm512_mul_ps(vone_minus_rho, d));
    // (1 - rho) * d * d is ((1 - rho) * d) * d, as the scalar expression associates.
    const __m512 g2i = _mm512_add_ps(_mm512_mul_ps(vrho, _mm512_maskz_loadu_ps(m, g2 + i)),
                                     _mm512_mul_ps(_mm512_mul_ps(vone_minus_rho, d), d));
    _mm512_mask_storeu_ps(g + i, m, gi);
    _mm512_mask_storeu_ps(g2 + i, m, g2i);
    const __m512 denom =
        _mm512_sqrt_ps(_mm512_add_ps(_mm512_sub_ps(g2i, _mm512_mul_ps(gi, gi)), veps));
    const __m512 step = _mm512_div_ps(_mm512_mul_ps(vlr, d), denom);
    _mm512_mask_storeu_ps(p + i, m, _mm512_sub_ps(_mm512_maskz_loadu_ps(m, p + i), step));
  };
  size_t i = 0;
  for (; i + 16 <= count; i += 16)
    update(i, 0xFFFF);
  if (i < count) update(i, tail_mask(count - i));
}

void f32_column_sum_avx512(int rows, int cols, const float* grad, float* grad_bias) {
  // Up to 8 vectors of running sums stay in registers over all rows (a convolution's 12,800 rows
  // of 32 columns are 2); the scalar loop reloaded and stored its sums every row. Each column
  // still adds its rows in row order.
  constexpr int kVectors = 8;
  for (int c0 = 0; c0 < cols; c0 += 16 * kVectors) {
    const int width = cols - c0 < 16 * kVectors ? cols - c0 : 16 * kVectors;
    const int vectors = (width + 15) / 16;
    __mmask16 m[kVectors];
    __m512 sum[kVectors];
    for (int v = 0; v < kVectors; ++v) {
      const int left = width - 16 * v;
      m[v] = left >= 16 ? static_cast<__mmask16>(0xFFFF)
                        : tail_mask(left > 0 ? static_cast<size_t>(left) : 0);
      sum[v] = v < vectors ? _mm512_maskz_loadu_ps(m[v], grad + c0 + 16 * v) : _mm512_setzero_ps();
    }
    for (int r = 1; r < rows; ++r) {
      const float* row = grad + static_cast<ptrdiff_t>(r) * cols + c0;
#pragma GCC unroll 8
      for (int v = 0; v < kVectors; ++v) {
        if (v < vectors) sum[v] = _mm512_add_ps(sum[v], _mm512_maskz_loadu_ps(m[v], row + 16 * v));
      }
    }
    for (int v = 0; v < vectors; ++v)
      _mm512_mask_storeu_ps(grad_bias + c0 + 16 * v, m[v], sum[v]);
  }
}

}  // namespace rls::kernels::internal
