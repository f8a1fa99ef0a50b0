// Small products, the shapes the direct paths take (kernels/gemm_small_avx512.cc, and
// gemm_small_loops.h for AVX2 and NEON: fewer than 2^20 multiply-adds; NT with m or n <= 8 and k
// of a vector at least, or op(B) = B with n of a vector at least and k <= 32 or m <= 8), with their
// tails and the shapes around them that go to the blocked path instead. Checked as in
// gemm_test.cc: every path within the stated bound of the exact product, and bit-identical for 1,
// 2 and 3 workers; and each path's direct GEMM called on its own, where it takes the shape.
#include <gtest/gtest.h>

#include <vector>

#include "gemm_test_util.h"
#include "kernel_test_util.h"
#include "kernels/gemm.h"
#include "kernels/gemm_internal.h"
#include "kernels/kernel_path.h"

namespace rls::kernels {
namespace {

using gemm_testing::check_case;
using gemm_testing::GemmCase;
using gemm_testing::make_shape;

// Every tail of the 4x4 dot tile, the 16-lane k step and the 16-column vectors.
const int kSmallSizes[] = {1, 3, 4, 5, 7, 8, 15, 16, 17, 31, 32, 33};
const float kAlphas[] = {1.0f, 1.5f, -0.5f};
const float kBetas[] = {0.0f, 1.0f, 0.5f};

// Cycles alpha, beta (0 over a C of NaN), padding and the epilogue through the cases.
GemmCase small_case(int m, int n, int k, int t, int index) {
  GemmCase gc;
  gc.shape = make_shape(m, n, k, (t & 1) != 0, (t & 2) != 0, index % 3 == 0 ? 0 : index % 5 + 1);
  gc.shape.alpha = kAlphas[index % 3];
  gc.shape.beta = kBetas[(index / 3) % 3];
  gc.bias = index % 2 == 0;
  gc.relu = (index / 2) % 2 == 1;
  gc.mask = index % 3 != 2;
  return gc;
}

TEST(GemmSmall, OutputLayerShapesAndTheirTails) {
  const int dims[][3] = {{32, 4, 512}, {4, 512, 32}, {32, 512, 4}, {1, 4, 512},
                         {33, 5, 513}, {5, 513, 33}, {31, 17, 3}};
  int index = 0;
  for (const auto& dim : dims) {
    for (int t = 0; t < 4; ++t) {
      for (int variant = 0; variant < 3; ++variant) {
        check_case(small_case(dim[0], dim[1], dim[2], t, index), 500 + index);
        ++index;
      }
    }
  }
}

// Each size in each role: the rows and columns of the dot tile (NT), the rows and vectors of the
// stream tile with small k or small m (NN, TN), and the same shapes in the combinations the small
// path leaves to the blocked one.
TEST(GemmSmall, EverySizeInEveryRole) {
  int index = 0;
  for (int x : kSmallSizes) {
    const int dims[][3] = {{x, 4, 96},      {4, x, 100},  {32, x, 64},    {x, 100, 32},
                           {32, 48 + x, x}, {x, 33, 200}, {9, 16 + x, 17}};
    for (const auto& dim : dims) {
      for (int t = 0; t < 4; ++t) {
        // The parameters advance once per shape, not with t, so every combination of them
        // meets every transpose combination.
        check_case(small_case(dim[0], dim[1], dim[2], t, index / 4 + t), 900 + index,
                   /*three_workers=*/index % 2 == 0);
        ++index;
      }
    }
  }
}

// x86 builds only: kernels/CMakeLists.txt compiles the AVX-512 files there.
#if defined(__x86_64__) || defined(__i386__)
// The dispatch rule takes the output layer's three products, so the batteries above exercise the
// direct path rather than only the blocked one; and the direct path alone matches the reference.
TEST(GemmSmall, DirectPathTakesTheOutputLayerShapes) {
  if (!kernel_path_supported(KernelPath::kAvx512)) GTEST_SKIP() << "no AVX-512 on this CPU";
  struct Shape {
    int m, n, k;
    bool ta, tb;
  };
  const Shape taken[] = {
      {32, 4, 512, false, true}, {4, 512, 32, true, false}, {32, 512, 4, false, false}};
  int seed = 1;
  for (const Shape& q : taken) {
    GemmCase gc;
    gc.shape = make_shape(q.m, q.n, q.k, q.ta, q.tb, 2);
    gc.shape.alpha = 0.75f;
    gc.shape.beta = 0.5f;
    gc.bias = true;
    gc.mask = true;
    testing::TestRng rng(seed++);
    const gemm_testing::GemmData d(gc, rng);
    const GemmEpilogue e = d.epilogue(gc);
    std::vector<float> direct = d.c;
    ASSERT_TRUE(internal::f32_gemm_avx512_small(gc.shape, d.a.data(), d.b.data(), direct.data(), e))
        << q.m << "x" << q.n << "x" << q.k;
    const gemm_testing::Reference ref = gemm_testing::exact_gemm(gc, d);
    gemm_testing::expect_close(gc, d, ref, direct, "direct path");
  }
  // 2^20 multiply-adds and more is the blocked path's (the pool may split it).
  GemmCase big;
  big.shape = make_shape(32, 512, 64, false, false);
  testing::TestRng rng(3);
  const gemm_testing::GemmData d(big, rng);
  std::vector<float> c = d.c;
  EXPECT_FALSE(
      internal::f32_gemm_avx512_small(big.shape, d.a.data(), d.b.data(), c.data(), GemmEpilogue{}));
}
#endif

// The direct path of each instruction set the build has, by the kernel path that dispatches to it
// (null for the scalar path, which has none).
using SmallGemm = bool (*)(const GemmShape&, const float*, const float*, float*,
                           const GemmEpilogue&);
SmallGemm small_gemm_of(KernelPath path) {
  switch (path) {
#if defined(__x86_64__) || defined(__i386__)
    case KernelPath::kAvx2Fma:
      return internal::f32_gemm_avx2_small;
    case KernelPath::kAvx512:
      return internal::f32_gemm_avx512_small;
#endif
#if defined(__aarch64__)
    case KernelPath::kNeon:
      return internal::f32_gemm_neon_small;
#endif
    default:
      return nullptr;
  }
}

// Every path as check_case does (bound, 1 = 2 workers), then each direct path on its own: when it
// takes the shape, within the bound of the exact product, and the dispatched GEMM on its path
// bit-identical to it with 1 and 2 workers (so the dispatcher routes the shape there whatever the
// pool). Counts, per path, the cases a direct path took.
void check_direct(const GemmCase& gc, uint64_t seed, std::vector<int>* taken) {
  check_case(gc, seed, /*three_workers=*/false);
  SCOPED_TRACE(gemm_testing::describe(gc));
  testing::TestRng rng(seed);
  const gemm_testing::GemmData d(gc, rng);
  const GemmEpilogue e = d.epilogue(gc);
  const std::vector<KernelPath> paths = testing::paths_under_test();
  taken->resize(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    const SmallGemm small = small_gemm_of(paths[i]);
    if (small == nullptr) continue;
    SCOPED_TRACE(kernel_path_name(paths[i]));
    std::vector<float> direct = d.c;
    if (!small(gc.shape, d.a.data(), d.b.data(), direct.data(), e)) continue;
    ++(*taken)[i];
    gemm_testing::expect_close(gc, d, gemm_testing::exact_gemm(gc, d), direct, "direct path");
    EXPECT_TRUE(testing::same_bits(direct, gemm_testing::run_gemm(gc, d, paths[i], 1)))
        << "dispatched (1 worker) differs from the direct path";
    EXPECT_TRUE(testing::same_bits(direct, gemm_testing::run_gemm(gc, d, paths[i], 2)))
        << "dispatched (2 workers) differs from the direct path";
  }
}

// A direct path must have taken at least `share` of the cases, or the battery tested the blocked
// path instead.
void expect_taken(const std::vector<int>& taken, int cases, double share) {
  const std::vector<KernelPath> paths = testing::paths_under_test();
  for (size_t i = 0; i < paths.size() && i < taken.size(); ++i) {
    if (small_gemm_of(paths[i]) == nullptr) continue;
    EXPECT_GE(taken[i], share * cases)
        << kernel_path_name(paths[i]) << " took " << taken[i] << " of " << cases;
  }
}

// The output layer's three products and a few nearby are taken by every direct path the CPU can
// run, and its batch-1 forward pass; 2^20 multiply-adds and more are not.
TEST(GemmSmall, EveryDirectPathTakesTheOutputLayerShapes) {
  struct Shape {
    int m, n, k;
    bool ta, tb;
  };
  const Shape taken[] = {{32, 4, 512, false, true},  {4, 512, 32, true, false},
                         {32, 512, 4, false, false}, {1, 4, 512, false, true},
                         {4, 512, 1, true, false},   {32, 8, 17, false, true}};
  int seed = 41;
  std::vector<int> counts;
  for (const Shape& q : taken) {
    GemmCase gc;
    gc.shape = make_shape(q.m, q.n, q.k, q.ta, q.tb, 3);
    gc.shape.alpha = -0.5f;
    gc.shape.beta = 0.0f;
    gc.bias = true;
    gc.relu = true;
    gc.mask = true;
    check_direct(gc, seed++, &counts);
  }
  expect_taken(counts, 6, 1.0);
  GemmCase big;
  big.shape = make_shape(32, 512, 64, false, false);
  testing::TestRng rng(5);
  const gemm_testing::GemmData d(big, rng);
  for (KernelPath path : testing::paths_under_test()) {
    const SmallGemm small = small_gemm_of(path);
    if (small == nullptr) continue;
    std::vector<float> c = d.c;
    EXPECT_FALSE(small(big.shape, d.a.data(), d.b.data(), c.data(), GemmEpilogue{}))
        << kernel_path_name(path);
  }
}

// Ragged shapes: m and n through the primes to 37 against each other, k through the tails of the
// k vector and the tile (and 512, the output layer's), every transpose combination.
TEST(GemmSmall, PrimeShapesOnEveryDirectPath) {
  const int primes[] = {1, 2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37};
  const int ks[] = {4, 16, 17, 512, 1, 3, 7, 9, 31, 37};
  std::vector<int> counts;
  int index = 0;
  for (int m : primes) {
    for (int n : primes) {
      const int k = ks[index % 10];
      check_direct(small_case(m, n, k, index % 4, index), 3000 + index, &counts);
      ++index;
    }
  }
  expect_taken(counts, index, 0.25);
}

// Random shapes with m, n, k in 1..40 (k also 4, 16, 17 and 512), with every parameter of
// small_case.
TEST(GemmSmall, RandomRaggedShapesOnEveryDirectPath) {
  testing::TestRng rng(2024);
  const int ks[] = {4, 16, 17, 512};
  constexpr int kCases = 320;
  std::vector<int> counts;
  for (int index = 0; index < kCases; ++index) {
    const int m = rng.uniform_int(1, 40);
    const int n = rng.uniform_int(1, 40);
    const int k = index % 3 == 0 ? ks[(index / 3) % 4] : rng.uniform_int(1, 40);
    check_direct(small_case(m, n, k, index % 4, index / 4 + index % 4), 5000 + index, &counts);
  }
  expect_taken(counts, kCases, 0.25);
}

}  // namespace
}  // namespace rls::kernels
