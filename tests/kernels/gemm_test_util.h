// Helpers of the GEMM tests (gemm_test.cc, gemm_small_test.cc): operands with poisoned padding, a
// double-precision evaluation with the error bound stated in gemm_test.cc, and a check of every
// path against it with 1, 2 and 3 workers.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "kernel_test_util.h"
#include "kernels/gemm.h"
#include "kernels/kernel_path.h"

namespace rls::kernels::gemm_testing {

using testing::kUnitRoundoff;
using testing::PathScope;
using testing::TestRng;

inline constexpr float kCPadSentinel = 12345.0f;

struct GemmCase {
  GemmShape shape;
  bool bias = false;
  bool relu = false;
  bool mask = false;
};

// Operands laid out as the shape says, with leading-dimension padding poisoned by NaN (A, B) so a
// kernel that reads outside op(A), op(B) gives NaN, and C's padding holding a sentinel that must
// survive.
struct GemmData {
  std::vector<float> a, b, c, bias, mask;
  int a_rows = 0, b_rows = 0;

  GemmData(const GemmCase& gc, TestRng& rng) {
    const GemmShape& s = gc.shape;
    a_rows = s.trans_a ? s.k : s.m;
    const int a_cols = s.trans_a ? s.m : s.k;
    b_rows = s.trans_b ? s.n : s.k;
    const int b_cols = s.trans_b ? s.k : s.n;
    a.assign(static_cast<size_t>(a_rows) * s.lda, testing::quiet_nan());
    b.assign(static_cast<size_t>(b_rows) * s.ldb, testing::quiet_nan());
    c.assign(static_cast<size_t>(s.m) * s.ldc, kCPadSentinel);
    for (int r = 0; r < a_rows; ++r)
      for (int q = 0; q < a_cols; ++q)
        a[static_cast<size_t>(r) * s.lda + q] = rng.uniform(-1, 1);
    for (int r = 0; r < b_rows; ++r)
      for (int q = 0; q < b_cols; ++q)
        b[static_cast<size_t>(r) * s.ldb + q] = rng.uniform(-1, 1);
    for (int i = 0; i < s.m; ++i)
      for (int j = 0; j < s.n; ++j)
        c[static_cast<size_t>(i) * s.ldc + j] =
            s.beta == 0.0f ? testing::quiet_nan() : rng.uniform(-1, 1);
    bias.resize(s.n);
    testing::fill_uniform(rng, bias);
    mask.resize(static_cast<size_t>(s.m) * s.n);
    // About a third of the mask is <= 0, as after a ReLU (exact zeros included).
    for (float& x : mask)
      x = rng.uniform(-0.5f, 1.0f) < 0.0f ? 0.0f : rng.uniform(-0.2f, 1.0f);
  }

  float op_a(const GemmShape& s, int i, int p) const {
    return s.trans_a ? a[static_cast<size_t>(p) * s.lda + i]
                     : a[static_cast<size_t>(i) * s.lda + p];
  }
  float op_b(const GemmShape& s, int p, int j) const {
    return s.trans_b ? b[static_cast<size_t>(j) * s.ldb + p]
                     : b[static_cast<size_t>(p) * s.ldb + j];
  }
  GemmEpilogue epilogue(const GemmCase& gc) const {
    GemmEpilogue e;
    e.bias = gc.bias ? bias.data() : nullptr;
    e.relu = gc.relu;
    if (gc.mask) {
      e.relu_mask = mask.data();
      e.ldm = gc.shape.n;
    }
    return e;
  }
};

struct Reference {
  std::vector<double> value;  // exact up to double rounding
  std::vector<double> bound;  // gamma_n * S per element
};

inline Reference exact_gemm(const GemmCase& gc, const GemmData& d) {
  const GemmShape& s = gc.shape;
  Reference ref;
  ref.value.resize(static_cast<size_t>(s.m) * s.n);
  ref.bound.resize(ref.value.size());
  const int blocks = (s.k + 255) / 256 + 1;
  const double n_ops = s.k + 2.0 * blocks + 4.0;
  const double gamma = n_ops * kUnitRoundoff / (1.0 - n_ops * kUnitRoundoff);
  for (int i = 0; i < s.m; ++i) {
    for (int j = 0; j < s.n; ++j) {
      double dot = 0.0, abs_dot = 0.0;
      for (int p = 0; p < s.k; ++p) {
        const double prod = static_cast<double>(d.op_a(s, i, p)) * d.op_b(s, p, j);
        dot += prod;
        abs_dot += std::fabs(prod);
      }
      double v = static_cast<double>(s.alpha) * dot;
      double mag = std::fabs(s.alpha) * abs_dot;
      if (s.beta != 0.0f) {
        const double old = d.c[static_cast<size_t>(i) * s.ldc + j];
        v += static_cast<double>(s.beta) * old;
        mag += std::fabs(s.beta * old);
      }
      if (gc.bias) {
        v += d.bias[j];
        mag += std::fabs(d.bias[j]);
      }
      if (gc.relu) v = v > 0.0 ? v : 0.0;
      if (gc.mask && !(d.mask[static_cast<size_t>(i) * s.n + j] > 0.0f)) v = 0.0;
      const size_t idx = static_cast<size_t>(i) * s.n + j;
      ref.value[idx] = v;
      // The smallest normal float covers results that underflow.
      ref.bound[idx] = gamma * mag + 1e-37;
    }
  }
  return ref;
}

// Runs the dispatched GEMM on the given path and worker count; returns C (padding included).
inline std::vector<float> run_gemm(const GemmCase& gc, const GemmData& d, KernelPath path,
                                   int workers) {
  PathScope scope(path, workers);
  std::vector<float> c = d.c;
  const size_t bytes = f32_gemm_scratch_bytes(gc.shape);
  // Misalign the scratch on purpose: the kernels must align it themselves.
  std::vector<unsigned char> scratch(bytes + 3);
  const Status status = f32_gemm(gc.shape, d.a.data(), d.b.data(), c.data(), d.epilogue(gc),
                                 bytes ? scratch.data() + 3 : nullptr, bytes);
  EXPECT_TRUE(status.ok()) << status.message();
  return c;
}

inline void expect_close(const GemmCase& gc, const GemmData& d, const Reference& ref,
                         const std::vector<float>& c, const char* what) {
  const GemmShape& s = gc.shape;
  int reported = 0;
  for (int i = 0; i < s.m; ++i) {
    for (int j = 0; j < s.ldc; ++j) {
      const float got = c[static_cast<size_t>(i) * s.ldc + j];
      if (j >= s.n) {
        if (got != kCPadSentinel && reported++ < 3) {
          ADD_FAILURE() << what << ": wrote C padding at (" << i << ", " << j << ")";
        }
        continue;
      }
      const size_t idx = static_cast<size_t>(i) * s.n + j;
      const double err = std::fabs(static_cast<double>(got) - ref.value[idx]);
      if (!(err <= ref.bound[idx]) && reported++ < 3) {
        ADD_FAILURE() << what << ": C(" << i << ", " << j << ") = " << got << ", exact "
                      << ref.value[idx] << ", error " << err << " > bound " << ref.bound[idx];
      }
    }
  }
  (void)d;
}

inline std::string describe(const GemmCase& gc) {
  const GemmShape& s = gc.shape;
  char text[256];
  std::snprintf(text, sizeof text,
                "m=%d n=%d k=%d trans_a=%d trans_b=%d lda=%d ldb=%d ldc=%d alpha=%g beta=%g "
                "bias=%d relu=%d mask=%d",
                s.m, s.n, s.k, s.trans_a, s.trans_b, s.lda, s.ldb, s.ldc, s.alpha, s.beta, gc.bias,
                gc.relu, gc.mask);
  return text;
}

// Every path within the bound of the exact result, and each path bit-identical for 1, 2 and 3
// workers.
inline void check_case(const GemmCase& gc, uint64_t seed, bool three_workers = true) {
  SCOPED_TRACE(describe(gc));
  TestRng rng(seed);
  const GemmData d(gc, rng);
  const Reference ref = exact_gemm(gc, d);
  for (KernelPath path : testing::paths_under_test()) {
    SCOPED_TRACE(kernel_path_name(path));
    const std::vector<float> one = run_gemm(gc, d, path, 1);
    expect_close(gc, d, ref, one, "1 worker");
    const std::vector<float> two = run_gemm(gc, d, path, 2);
    EXPECT_TRUE(testing::same_bits(one, two)) << "2 workers differ from 1";
    if (three_workers) {
      const std::vector<float> three = run_gemm(gc, d, path, 3);
      EXPECT_TRUE(testing::same_bits(one, three)) << "3 workers differ from 1";
    }
  }
}

inline GemmShape make_shape(int m, int n, int k, bool trans_a, bool trans_b, int pad = 0) {
  GemmShape s;
  s.m = m;
  s.n = n;
  s.k = k;
  s.trans_a = trans_a;
  s.trans_b = trans_b;
  s.lda = (trans_a ? m : k) + pad;
  s.ldb = (trans_b ? k : n) + pad;
  s.ldc = n + pad;
  return s;
}

}  // namespace rls::kernels::gemm_testing
