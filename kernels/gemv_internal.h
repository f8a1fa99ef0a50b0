// What gemv.cc dispatches to. Not part of the public API; only the files of kernels/ include it.
#pragma once

namespace rls::kernels::internal {

// Rows [row_begin, row_end) of y = relu?(W x + bias), as f32_gemv defines it.
void f32_gemv_rows_avx512(int row_begin, int row_end, int k, int ldw, const float* w,
                          const float* x, const float* bias, bool relu, float* y);

}  // namespace rls::kernels::internal
