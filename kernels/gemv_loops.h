// The matrix-vector product's rows over a per-ISA vector type V (simd_avx2.h, simd_avx512.h,
// simd_neon.h), instantiated by gemv_avx2.cc, gemv_avx512.cc and gemv_neon.cc. Bound by reading
// W (fc1: 6.4 MB from L3), so the order of the reads is what matters: one row at a time reads W
// as a single linear stream, and a software prefetch 4 KB ahead keeps it coming (four rows at a
// time, four streams 12.5 KB apart, measured slower for fc1 on AVX-512: BENCHMARKS.md).
// Each row is kAccumulators vectors of running sums over kAccumulators * kLanes-float slices of
// the row, the tail in the first, then one pairwise tree and V::reduce_add: formed the same way
// in any row grouping, so the split of the rows over workers changes no bits. The rounding is
// not the scalar k-order loop's (gemv.h says so). Internal linkage on purpose: this header is
// compiled with several ISAs' flags. Only the files of kernels/ include it.
#pragma once

#include <cstddef>

namespace rls::kernels::internal {
namespace {

// How far ahead of the read the prefetch runs, in floats: 4 KB (measured 512..2048 on Zen 5).
constexpr int kGemvPrefetchAhead = 1024;

template <typename V, int kAccumulators>
float gemv_row_dot(const float* row, const float* x, int k) {
  using Reg = typename V::Reg;
  constexpr int kL = V::kLanes;
  constexpr int kStep = kAccumulators * kL;
  Reg acc[kAccumulators];
  for (int a = 0; a < kAccumulators; ++a)
    acc[a] = V::zero();
  int p = 0;
  for (; p + kStep <= k; p += kStep) {
    // One prefetch per 64-byte line of the slice; prefetches never fault, so running past the
    // end of W is harmless.
    for (int q = 0; q < kStep; q += 16)
      V::prefetch(row + p + kGemvPrefetchAhead + q);
    for (int a = 0; a < kAccumulators; ++a)
      acc[a] = V::fma(V::load(row + p + a * kL), V::load(x + p + a * kL), acc[a]);
  }
  for (; p + kL <= k; p += kL)
    acc[0] = V::fma(V::load(row + p), V::load(x + p), acc[0]);
  if (p < k) {
    // Lanes past k load 0 from both: they add 0 * 0.
    acc[0] = V::fma(V::load_partial(row + p, k - p), V::load_partial(x + p, k - p), acc[0]);
  }
  for (int stride = 1; stride < kAccumulators; stride *= 2) {
    for (int a = 0; a + stride < kAccumulators; a += 2 * stride)
      acc[a] = V::add(acc[a], acc[a + stride]);
  }
  return V::reduce_add(acc[0]);
}

// Rows [row_begin, row_end) of y = relu?(W x + bias): the bias added to the dot product, then
// the ReLU (NaN gives 0), as the scalar loop finishes a row.
template <typename V, int kAccumulators>
void gemv_rows_loop(int row_begin, int row_end, int k, int ldw, const float* w, const float* x,
                    const float* bias, bool relu, float* y) {
  for (int j = row_begin; j < row_end; ++j) {
    float sum = gemv_row_dot<V, kAccumulators>(w + static_cast<ptrdiff_t>(j) * ldw, x, k);
    if (bias != nullptr) sum += bias[j];
    y[j] = relu && !(sum > 0.0f) ? 0.0f : sum;
  }
}

}  // namespace
}  // namespace rls::kernels::internal
