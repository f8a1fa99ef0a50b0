// AVX-512 matrix-vector product: gemv_loops.h with two 16-lane accumulators (32-float slices of
// each row, the tail in 16-float pieces into the first), the order this file has always summed
// in. Zen 5's time for fc1 this way is in BENCHMARKS.md.
// Compiled with the AVX-512 flags (this file only); reached only after cpuid said so.
#include "kernels/gemv_internal.h"
#include "kernels/gemv_loops.h"
#include "kernels/simd_avx512.h"

namespace rls::kernels::internal {

void f32_gemv_rows_avx512(int row_begin, int row_end, int k, int ldw, const float* w,
                          const float* x, const float* bias, bool relu, float* y) {
  gemv_rows_loop<VecAvx512, 2>(row_begin, row_end, k, ldw, w, x, bias, relu, y);
}

}  // namespace rls::kernels::internal
