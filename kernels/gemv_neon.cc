// NEON matrix-vector product: gemv_loops.h with four 4-lane accumulators (16-float slices, one
// cache line): two chains of 4-lane FMAs would leave most of a core's FMA latency exposed. Not
// timed on hardware (the tests run under qemu).
// Built on aarch64 only, where NEON is part of the baseline.
#include "kernels/gemv_internal.h"
#include "kernels/gemv_loops.h"
#include "kernels/simd_neon.h"

namespace rls::kernels::internal {

void f32_gemv_rows_neon(int row_begin, int row_end, int k, int ldw, const float* w, const float* x,
                        const float* bias, bool relu, float* y) {
  gemv_rows_loop<VecNeon, 4>(row_begin, row_end, k, ldw, w, x, bias, relu, y);
}

}  // namespace rls::kernels::internal
