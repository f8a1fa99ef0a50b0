// f32 GEMM, row-major: C[m x n] = alpha * op(A) * op(B) + beta * C, then the epilogue
// (+ bias[n] per column, then ReLU). op(A) is [m x k]: A is stored [m x k] (lda >= k), or
// [k x m] (lda >= m) when trans_a. op(B) is [k x n]: B is stored [k x n] (ldb >= n), or [n x k]
// (ldb >= k) when trans_b. C is [m x n] with ldc >= n and must not overlap A or B.
// When beta == 0, C is not read (it may hold NaN).
#pragma once

#include <cstddef>

#include "runtime/status.h"

namespace rls::kernels {

struct GemmShape {
  int m = 0;
  int n = 0;
  int k = 0;
  bool trans_a = false;
  bool trans_b = false;
  int lda = 0;
  int ldb = 0;
  int ldc = 0;
  float alpha = 1.0f;
  float beta = 0.0f;

  // C[m x n] = op(A) op(B) with every operand stored densely, row after row (A as [m][k], or
  // [k][m] transposed; B as [k][n], or [n][k] transposed): the leading dimensions follow.
  static GemmShape packed(int m, int n, int k, bool trans_a, bool trans_b) {
    GemmShape g;
    g.m = m;
    g.n = n;
    g.k = k;
    g.trans_a = trans_a;
    g.trans_b = trans_b;
    g.lda = trans_a ? m : k;
    g.ldb = trans_b ? k : n;
    g.ldc = n;
    return g;
  }
  static GemmShape nn(int m, int n, int k) { return packed(m, n, k, false, false); }
  static GemmShape nt(int m, int n, int k) { return packed(m, n, k, false, true); }
  static GemmShape tn(int m, int n, int k) { return packed(m, n, k, true, false); }
};

struct GemmEpilogue {
  const float* bias = nullptr;  // length n, added to every row of C; null for none
  bool relu = false;            // max(0, x) after the bias
  // The ReLU backward of the layer below, fused: when non-null, C[i][j] is set to 0 wherever
  // relu_mask[i * ldm + j] <= 0 (relu_mask is that layer's forward ReLU output, m x n, ldm >= n).
  // Applied last. Saves a pass over the input gradient of a fully connected layer.
  const float* relu_mask = nullptr;
  int ldm = 0;
};

// Scratch the dispatched GEMM needs for packed panels (all workers included).
size_t f32_gemm_scratch_bytes(const GemmShape& shape);
// The dispatched GEMM (active_kernel_path(), split over parallel_runner()).
Status f32_gemm(const GemmShape& shape, const float* a, const float* b, float* c,
                const GemmEpilogue& epilogue, void* scratch, size_t scratch_bytes);

// The plain triple-loop reference every optimised path is tested against. No scratch.
Status f32_gemm_scalar(const GemmShape& shape, const float* a, const float* b, float* c,
                       const GemmEpilogue& epilogue);

// Shared argument check: sizes, leading dimensions, null pointers, C overlapping A or B.
Status f32_gemm_validate(const GemmShape& shape, const float* a, const float* b, const float* c);

}  // namespace rls::kernels
