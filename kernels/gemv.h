// f32 matrix-vector product, the fully connected layer of a single input (the greedy action's
// forward pass): y[j] = relu?(bias[j] + sum_p w[j * ldw + p] * x[p]) for j < n, W stored [n][k]
// row-major as the network keeps its fc weights. Each weight is read once, in place.
// The dispatched version sums each dot product in interleaved partial sums on the vector paths
// (2 x 16 on AVX-512, 4 x 8 on AVX2, 4 x 4 on NEON), so it rounds differently from f32_gemm's
// row of a batch and from one path to another: use it where no result must match a batched one
// bit for bit. Rows are split over parallel_runner(); results do not depend on the split.
#pragma once

#include "runtime/status.h"

namespace rls::kernels {

struct GemvShape {
  int n = 0;    // outputs (rows of W)
  int k = 0;    // inputs
  int ldw = 0;  // >= k
};

Status f32_gemv(const GemvShape& shape, const float* w, const float* x, const float* bias,
                bool relu, float* y);
// Plain loops, the reference.
Status f32_gemv_scalar(const GemvShape& shape, const float* w, const float* x, const float* bias,
                       bool relu, float* y);

}  // namespace rls::kernels
