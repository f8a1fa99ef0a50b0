// int8 GEMM with the dequantisation fused in (see kernels/quantize.h for the scheme):
//   C[i][j] = relu?(a_scale * b_scales[j] * sum_p A[i][p] * B[j][p] + bias[j])
// A is uint8 activations [m x k] (lda >= k), B is int8 weights stored [n x k] (ldb >= k) -- the
// fully connected layout W[out][in], read row by row as stored -- and C is f32 [m x n] (ldc >= n).
// The sum is exact in int32 (k * 255 * 127 < 2^31 for k up to 66,000), so every path gives the
// same integers and the float epilogue is the only rounding.
//
// Portable scalar C++ is the reference and the Cortex-M path (where a DSP build may use SMLAD on
// the same loop); the dispatcher picks a faster path where one exists.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls::kernels {

struct S8GemmShape {
  int m = 0;
  int n = 0;
  int k = 0;
  int lda = 0;
  int ldb = 0;
  int ldc = 0;
};

// Largest k for which the int32 accumulator cannot overflow.
constexpr int kS8GemmMaxK = 66000;

Status s8_gemm_validate(const S8GemmShape& shape, const uint8_t* a, const int8_t* b,
                        const float* b_scales, const float* c);

// No packing today: 0. Kept so callers plan scratch the same way as for every kernel.
size_t s8_gemm_scratch_bytes(const S8GemmShape& shape);
Status s8_gemm(const S8GemmShape& shape, const uint8_t* a, float a_scale, const int8_t* b,
               const float* b_scales, const float* bias, bool relu, float* c, void* scratch,
               size_t scratch_bytes);

// The plain-loop reference.
Status s8_gemm_scalar(const S8GemmShape& shape, const uint8_t* a, float a_scale, const int8_t* b,
                      const float* b_scales, const float* bias, bool relu, float* c);

// sum_p a[p] * b[p], exact (k <= kS8GemmMaxK). The inner loop of every int8 kernel.
int32_t u8s8_dot(const uint8_t* a, const int8_t* b, int k);

}  // namespace rls::kernels
