// Small products, the shapes AVX-512's direct path takes (kernels/gemm_small_avx512.cc: fewer than
// 2^20 multiply-adds; NT with m or n <= 8 and k >= 16, or op(B) = B with n >= 16 and k <= 32 or
// m <= 8), with their tails and the shapes around them that go to the blocked path instead. Checked
// as in gemm_test.cc: every path within the stated bound of the exact product, and bit-identical
// for 1, 2 and 3 workers.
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

}  // namespace
}  // namespace rls::kernels
