// The elementwise loops over a per-ISA vector type V (simd_avx2.h, simd_avx512.h, simd_neon.h),
// instantiated by elementwise_avx2.cc, elementwise_avx512.cc and elementwise_neon.cc. Each does
// per element the float operations of elementwise_scalar.cc in the same order, with plain
// multiplies and adds (never V::fma) and correctly rounded sqrt and divide, so every path gives
// the scalar loop's bits. The templates have internal linkage on purpose: this header is compiled
// with several ISAs' flags, and no instantiation may be shared between their objects.
// Only the files of kernels/ include it.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rls::kernels::internal {
namespace {

template <typename V>
void from_u8_loop(size_t count, const uint8_t* in, float scale, float* out) {
  const typename V::Reg s = V::set1(scale);
  size_t i = 0;
  for (; i + V::kLanes <= count; i += V::kLanes)
    V::store(out + i, V::mul(V::from_u8(in + i), s));
  if (i < count) {
    const int n = static_cast<int>(count - i);
    V::store_partial(out + i, V::mul(V::from_u8_partial(in + i, n), s), n);
  }
}

template <typename V>
void relu_backward_loop(size_t count, const float* output, float* grad) {
  size_t i = 0;
  for (; i + V::kLanes <= count; i += V::kLanes)
    V::store(grad + i, V::keep_where_positive(V::load(output + i), V::load(grad + i)));
  if (i < count) {
    // Lanes past n load 0 from both, so they are never kept, and are never stored.
    const int n = static_cast<int>(count - i);
    V::store_partial(
        grad + i,
        V::keep_where_positive(V::load_partial(output + i, n), V::load_partial(grad + i, n)), n);
  }
}

template <typename V>
void column_sum_loop(int rows, int cols, const float* grad, float* grad_bias) {
  using Reg = typename V::Reg;
  constexpr int kL = V::kLanes;
  // Up to 8 vectors of running sums stay in registers over all rows (a convolution's 12,800 rows
  // of 32 columns are 4 AVX2 vectors); a loop over rows per column block would reload and store
  // them every row. Each column still adds its rows in row order, as the scalar loop does.
  constexpr int kVectors = 8;
  for (int c0 = 0; c0 < cols; c0 += kL * kVectors) {
    const int width = cols - c0 < kL * kVectors ? cols - c0 : kL * kVectors;
    const int full = width / kL;
    const int tail = width % kL;  // a partial vector after the full ones: full < kVectors then
    Reg sum[kVectors];
    for (int v = 0; v < kVectors; ++v)
      sum[v] = v < full ? V::load(grad + c0 + kL * v) : V::zero();
    Reg last = tail > 0 ? V::load_partial(grad + c0 + kL * full, tail) : V::zero();
    for (int r = 1; r < rows; ++r) {
      const float* row = grad + static_cast<ptrdiff_t>(r) * cols + c0;
#pragma GCC unroll 8
      for (int v = 0; v < kVectors; ++v) {
        if (v < full) sum[v] = V::add(sum[v], V::load(row + kL * v));
      }
      if (tail > 0) last = V::add(last, V::load_partial(row + kL * full, tail));
    }
    for (int v = 0; v < full; ++v)
      V::store(grad_bias + c0 + kL * v, sum[v]);
    if (tail > 0) V::store_partial(grad_bias + c0 + kL * full, last, tail);
  }
}

// One vector of the update; lanes past n are loaded as 0 (a finite step) and not stored.
template <typename V, bool kPartial>
void rmsprop_vector(int n, typename V::Reg lr, typename V::Reg rho, typename V::Reg one_minus_rho,
                    typename V::Reg epsilon, float* p, const float* grad, float* g, float* g2) {
  using Reg = typename V::Reg;
  auto load = [n](const float* a) { return kPartial ? V::load_partial(a, n) : V::load(a); };
  auto store = [n](float* a, Reg v) {
    if (kPartial) {
      V::store_partial(a, v, n);
    } else {
      V::store(a, v);
    }
  };
  const Reg d = load(grad);
  const Reg gi = V::add(V::mul(rho, load(g)), V::mul(one_minus_rho, d));
  // (1 - rho) * d * d is ((1 - rho) * d) * d, as the scalar expression associates.
  const Reg g2i = V::add(V::mul(rho, load(g2)), V::mul(V::mul(one_minus_rho, d), d));
  store(g, gi);
  store(g2, g2i);
  const Reg denom = V::sqrt(V::add(V::sub(g2i, V::mul(gi, gi)), epsilon));
  store(p, V::sub(load(p), V::div(V::mul(lr, d), denom)));
}

template <typename V>
void centred_rmsprop_loop(size_t count, float lr, float rho, float epsilon, float* p,
                          const float* grad, float* g, float* g2) {
  const typename V::Reg vlr = V::set1(lr), vrho = V::set1(rho), vomr = V::set1(1.0f - rho),
                        veps = V::set1(epsilon);
  size_t i = 0;
  for (; i + V::kLanes <= count; i += V::kLanes)
    rmsprop_vector<V, false>(V::kLanes, vlr, vrho, vomr, veps, p + i, grad + i, g + i, g2 + i);
  if (i < count) {
    rmsprop_vector<V, true>(static_cast<int>(count - i), vlr, vrho, vomr, veps, p + i, grad + i,
                            g + i, g2 + i);
  }
}

// One row of data[c] = relu?(data[c] + bias[c]); the flags are template arguments so the loop
// carries no test.
template <typename V, bool kBias, bool kRelu>
void bias_relu_row(int cols, const float* bias, float* row) {
  using Reg = typename V::Reg;
  auto apply = [&](Reg v, Reg b) {
    if (kBias) v = V::add(v, b);
    return kRelu ? V::relu(v) : v;
  };
  int c = 0;
  for (; c + V::kLanes <= cols; c += V::kLanes)
    V::store(row + c, apply(V::load(row + c), kBias ? V::load(bias + c) : V::zero()));
  if (c < cols) {
    const int n = cols - c;
    V::store_partial(
        row + c,
        apply(V::load_partial(row + c, n), kBias ? V::load_partial(bias + c, n) : V::zero()), n);
  }
}

template <typename V, bool kBias, bool kRelu>
void bias_relu_rows(int rows, int cols, const float* bias, float* data) {
  for (int r = 0; r < rows; ++r)
    bias_relu_row<V, kBias, kRelu>(cols, bias, data + static_cast<ptrdiff_t>(r) * cols);
}

template <typename V>
void bias_relu_loop(int rows, int cols, const float* bias, bool relu, float* data) {
  if (bias != nullptr) {
    if (relu) {
      bias_relu_rows<V, true, true>(rows, cols, bias, data);
    } else {
      bias_relu_rows<V, true, false>(rows, cols, bias, data);
    }
  } else if (relu) {
    bias_relu_rows<V, false, true>(rows, cols, bias, data);
  }
}

}  // namespace
}  // namespace rls::kernels::internal
