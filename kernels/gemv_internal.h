// What gemv.cc dispatches to. Not part of the public API; only the files of kernels/ (and the
// tests) include it. Every path's function has the same signature: rows [row_begin, row_end) of
// y = relu?(W x + bias), as f32_gemv defines it. The _scalar one sums each row in k order (the
// reference, f32_gemv_scalar); the vector ones sum in partial sums (gemv_loops.h), each row
// the same way whatever the rows around it. AVX2 and AVX-512 exist on x86 builds, NEON on
// aarch64.
#pragma once

namespace rls::kernels::internal {

void f32_gemv_rows_scalar(int row_begin, int row_end, int k, int ldw, const float* w,
                          const float* x, const float* bias, bool relu, float* y);
void f32_gemv_rows_avx2(int row_begin, int row_end, int k, int ldw, const float* w, const float* x,
                        const float* bias, bool relu, float* y);
void f32_gemv_rows_avx512(int row_begin, int row_end, int k, int ldw, const float* w,
                          const float* x, const float* bias, bool relu, float* y);
void f32_gemv_rows_neon(int row_begin, int row_end, int k, int ldw, const float* w, const float* x,
                        const float* bias, bool relu, float* y);

}  // namespace rls::kernels::internal
