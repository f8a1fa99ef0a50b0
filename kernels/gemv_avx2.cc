// AVX2+FMA matrix-vector product: gemv_loops.h with four 8-lane accumulators (32-float slices,
// the AVX-512 file's slice width). fc1 (512 x 3136) is bound by reading W either way: on Zen 3
// four measured a little faster than two or eight, and far faster than the scalar k-order loop.
// Compiled with -mavx2 -mfma (this file only); reached only after cpuid said so.
#include "kernels/gemv_internal.h"
#include "kernels/gemv_loops.h"
#include "kernels/simd_avx2.h"

namespace rls::kernels::internal {

void f32_gemv_rows_avx2(int row_begin, int row_end, int k, int ldw, const float* w, const float* x,
                        const float* bias, bool relu, float* y) {
  gemv_rows_loop<VecAvx2, 4>(row_begin, row_end, k, ldw, w, x, bias, relu, y);
}

}  // namespace rls::kernels::internal
