// im2col/col2im with AVX-512 moves: a run (one kernel row, kernel_w * in_c floats: 8 for conv1,
// 128 for conv2, 192 for conv3) in 16-float vectors and one masked vector for the tail, where
// the baseline build moves 4 floats at a time. The loops are im2col_loops.h's.
// Compiled with -mavx512f -mavx512dq -mavx512bw -mavx512vl (this file only); reached only after
// cpuid said so.
#include <immintrin.h>

#include "kernels/im2col_internal.h"
#include "kernels/im2col_loops.h"

namespace rls::kernels::internal {
namespace {

inline __mmask16 lanes(int count) {
  return static_cast<__mmask16>((1u << count) - 1u);
}

struct Avx512Runs {
  static void copy(float* dst, const float* src, int count) {
    if (count == 8) {  // conv1's kernel row
      _mm256_storeu_ps(dst, _mm256_loadu_ps(src));
      return;
    }
    int i = 0;
    for (; i + 16 <= count; i += 16)
      _mm512_storeu_ps(dst + i, _mm512_loadu_ps(src + i));
    if (i < count) {
      const __mmask16 m = lanes(count - i);
      _mm512_mask_storeu_ps(dst + i, m, _mm512_maskz_loadu_ps(m, src + i));
    }
  }
  static void zero(float* dst, int count) {
    int i = 0;
    for (; i + 16 <= count; i += 16)
      _mm512_storeu_ps(dst + i, _mm512_setzero_ps());
    if (i < count) _mm512_mask_storeu_ps(dst + i, lanes(count - i), _mm512_setzero_ps());
  }
  // One addition per element, as the baseline's dst[i] += src[i].
  static void add(float* dst, const float* src, int count) {
    int i = 0;
    for (; i + 16 <= count; i += 16)
      _mm512_storeu_ps(dst + i, _mm512_add_ps(_mm512_loadu_ps(dst + i), _mm512_loadu_ps(src + i)));
    if (i < count) {
      const __mmask16 m = lanes(count - i);
      _mm512_mask_storeu_ps(
          dst + i, m,
          _mm512_add_ps(_mm512_maskz_loadu_ps(m, dst + i), _mm512_maskz_loadu_ps(m, src + i)));
    }
  }
};

}  // namespace

void f32_im2col_avx512(const Conv2dShape& s, const float* input, int row_begin, int row_end,
                       int col_begin, int col_end, float* out, ptrdiff_t ldo) {
  im2col_loops<Avx512Runs>(s, input, row_begin, row_end, col_begin, col_end, out, ldo);
}

void f32_col2im_add_avx512(const Conv2dShape& s, const float* cols, int row_begin, int row_end,
                           float* grad_input) {
  col2im_add_loops<Avx512Runs>(s, cols, row_begin, row_end, grad_input);
}

}  // namespace rls::kernels::internal
