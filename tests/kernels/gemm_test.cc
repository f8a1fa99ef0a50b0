// The dispatched GEMM against a double-precision evaluation of the definition and against the
// scalar reference, on random and directed shapes, every transpose combination, alpha/beta
// (including beta = 0 over a C full of NaN), the epilogue, and 1, 2 and 3 workers.
//
// Tolerance. Every path forms each C element from k products accumulated in float (with or
// without FMA, in k blocks of at most 320 (256 on AVX-512) whose partial results alpha * acc are
// added to C; AVX-512's small direct path instead sums 16 k lanes and adds them in a tree, where no
// product meets more additions), then beta * C, the bias and ReLU. By the standard bound on
// recursive summation, which holds for any order of the additions (Higham, Thm 3.1 and ch. 4), the
// computed value differs from the exact one by at most gamma_n * S with S = |alpha| sum |a||b| +
// |beta||c| + |bias|, n = k + 2 * (number of k blocks) + 4 roundings, gamma_n = n u / (1 - n u),
// u = 2^-24. ReLU is 1-Lipschitz and the mask exact, so the bound survives them. The check uses
// that bound against a double evaluation (whose own error is ~1e-16 relative, negligible).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "gemm_test_util.h"
#include "kernel_test_util.h"
#include "kernels/gemm.h"
#include "kernels/kernel_path.h"
#include "runtime/host/heap_guard.h"

namespace rls::kernels {
namespace {

using gemm_testing::check_case;
using gemm_testing::GemmCase;
using gemm_testing::GemmData;
using gemm_testing::make_shape;
using gemm_testing::run_gemm;
using testing::PathScope;
using testing::TestRng;

// Sizes around every blocking boundary of the paths: MR = 6 (AVX2) / 12 (AVX-512) / 8 (NEON),
// NR = 16 / 32 / 12, KC <= 320 (AVX2) or 256 (AVX-512) with k split into equal blocks, NC = 512,
// MC = 256 KB / (4 KC) rows (204 at KC = 320, 1,024 at KC = 64), the C^T choice at m = 24 and 64
// and n = 16, plus 1 and primes.
const int kRowSizes[] = {1,  2,  3,  4,  5,  6,  7,  8,  9,  11, 12,  13,  17,  23,  24,
                         25, 31, 32, 33, 37, 47, 48, 49, 61, 97, 127, 203, 204, 205, 211};
const int kColSizes[] = {1,  2,  3,  4,  5,  7,  8,  9,  11, 12, 13, 15,  16,  17,  23,
                         24, 25, 31, 32, 33, 47, 48, 49, 64, 65, 97, 127, 511, 512, 513};
const int kDepths[] = {1,   2,   3,   5,   7,   8,   9,   15,  16,  17,  31,  61, 64,
                       127, 255, 256, 257, 319, 320, 321, 330, 577, 640, 641, 997};
const float kAlphas[] = {1.0f, -0.5f, 2.25f, 0.0f, 1.0f};
const float kBetas[] = {0.0f, 1.0f, -1.5f, 0.5f, 0.0f};

TEST(Gemm, RandomShapesMatchExactWithinBound) {
  TestRng rng(2024);
  int cases = 0;
  while (cases < 260) {
    const int m = rng.pick(kRowSizes);
    const int n = rng.pick(kColSizes);
    const int k = rng.pick(kDepths);
    if (static_cast<double>(m) * n * k > 2.5e6) continue;  // keep the double reference cheap
    GemmCase gc;
    // Cycle the transpose combinations so each gets a quarter of the cases.
    gc.shape = make_shape(m, n, k, (cases & 1) != 0, (cases & 2) != 0,
                          rng.uniform_int(0, 1) * rng.uniform_int(1, 5));
    gc.shape.alpha = rng.pick(kAlphas);
    gc.shape.beta = rng.pick(kBetas);
    gc.bias = rng.uniform_int(0, 1) == 1;
    gc.relu = rng.uniform_int(0, 1) == 1;
    gc.mask = rng.uniform_int(0, 3) == 0;
    check_case(gc, 100 + cases, /*three_workers=*/(cases % 3) == 0);
    ++cases;
  }
}

TEST(Gemm, EveryTransposeCombinationAtBlockBoundaries) {
  const int dims[][3] = {{6, 16, 320},   {7, 17, 321}, {12, 32, 640}, {205, 33, 320},
                         {1025, 16, 64}, {5, 513, 9},  {8, 12, 1},    {1, 1, 1}};
  int seed = 1;
  for (const auto& dim : dims) {
    for (int t = 0; t < 4; ++t) {
      GemmCase gc;
      gc.shape = make_shape(dim[0], dim[1], dim[2], (t & 1) != 0, (t & 2) != 0, 3);
      gc.shape.beta = 0.5f;
      gc.bias = true;
      gc.relu = true;
      check_case(gc, seed++);
    }
  }
}

// The shapes of one DQN training step at batch 32 (forward, weight and input gradients).
TEST(Gemm, DqnTrainingShapes) {
  struct Dqn {
    int m, n, k;
    bool ta, tb, epilogue;
  };
  const Dqn shapes[] = {
      {12800, 32, 64, false, true, true},    // conv1 forward
      {2592, 64, 512, false, true, true},    // conv2 forward
      {1568, 64, 576, false, true, true},    // conv3 forward
      {32, 512, 3136, false, true, true},    // fc1 forward
      {32, 4, 512, false, true, false},      // out forward
      {512, 3136, 32, true, false, false},   // fc1 dW
      {32, 3136, 512, false, false, false},  // fc1 dX
      {64, 576, 1568, true, false, false},   // conv3 dW
      {1568, 576, 64, false, false, false},  // conv3 dX
  };
  int seed = 7;
  for (const Dqn& q : shapes) {
    GemmCase gc;
    gc.shape = make_shape(q.m, q.n, q.k, q.ta, q.tb);
    gc.bias = q.epilogue;
    gc.relu = q.epilogue;
    check_case(gc, seed++, /*three_workers=*/false);
  }
}

TEST(Gemm, BetaZeroNeverReadsC) {
  GemmCase gc;
  gc.shape = make_shape(13, 29, 37, false, false, 2);
  gc.shape.beta = 0.0f;  // GemmData fills C with NaN
  for (KernelPath path : testing::paths_under_test()) {
    TestRng rng(5);
    const GemmData d(gc, rng);
    const std::vector<float> c = run_gemm(gc, d, path, 1);
    for (int i = 0; i < gc.shape.m; ++i)
      for (int j = 0; j < gc.shape.n; ++j)
        ASSERT_TRUE(std::isfinite(c[static_cast<size_t>(i) * gc.shape.ldc + j]))
            << kernel_path_name(path) << " (" << i << ", " << j << ")";
  }
}

TEST(Gemm, ReluAndMaskMatchTheirDefinitions) {
  // Exact inputs (small integers) so every path gives the exact result and equality is fair.
  GemmShape s = make_shape(2, 3, 2, false, false);
  const float a[] = {1, 2, -1, 3};
  const float b[] = {1, -2, 0, 1, 1, -1};
  const float bias[] = {0.5f, 0, -4};
  const float mask[] = {1, 0, 1, -1, 2, 3};
  // a*b = [[3, 0, -2], [2, 5, -3]]; + bias = [[3.5, 0, -6], [2.5, 5, -7]].
  const float want_relu[] = {3.5f, 0, 0, 2.5f, 5, 0};
  const float want_masked[] = {3.5f, 0, -6, 0, 5, -7};
  for (KernelPath path : testing::paths_under_test()) {
    PathScope scope(path, 1);
    std::vector<unsigned char> scratch(f32_gemm_scratch_bytes(s) + 1);
    float c[6];
    GemmEpilogue e;
    e.bias = bias;
    e.relu = true;
    ASSERT_TRUE(f32_gemm(s, a, b, c, e, scratch.data(), scratch.size()).ok());
    for (int i = 0; i < 6; ++i)
      EXPECT_EQ(c[i], want_relu[i]) << kernel_path_name(path) << i;
    e.relu = false;
    e.relu_mask = mask;
    e.ldm = 3;
    ASSERT_TRUE(f32_gemm(s, a, b, c, e, scratch.data(), scratch.size()).ok());
    for (int i = 0; i < 6; ++i)
      EXPECT_EQ(c[i], want_masked[i]) << kernel_path_name(path) << i;
  }
}

TEST(Gemm, ScratchForFewerWorkersStillGivesTheSameResult) {
  GemmCase gc;
  gc.shape = make_shape(300, 200, 100, false, true);
  TestRng rng(9);
  const GemmData d(gc, rng);
  const std::vector<float> one = run_gemm(gc, d, default_kernel_path(), 1);
  size_t one_worker_bytes = 0;
  {
    PathScope scope(default_kernel_path(), 1);
    one_worker_bytes = f32_gemm_scratch_bytes(gc.shape);
  }
  PathScope scope(default_kernel_path(), 2);
  std::vector<float> c = d.c;
  std::vector<unsigned char> scratch(one_worker_bytes + 1);
  ASSERT_TRUE(f32_gemm(gc.shape, d.a.data(), d.b.data(), c.data(), GemmEpilogue{},
                       one_worker_bytes ? scratch.data() : nullptr, one_worker_bytes)
                  .ok());
  EXPECT_TRUE(testing::same_bits(one, c));
}

TEST(Gemm, DoesNotAllocate) {
  GemmCase gc;
  gc.shape = make_shape(64, 96, 128, true, false);
  TestRng rng(3);
  GemmData d(gc, rng);
  PathScope scope(default_kernel_path(), 2);
  std::vector<unsigned char> scratch(f32_gemm_scratch_bytes(gc.shape) + 1);
  const uint64_t before = heap_guard::allocation_count();
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(f32_gemm(gc.shape, d.a.data(), d.b.data(), d.c.data(), GemmEpilogue{},
                         scratch.data(), scratch.size())
                    .ok());
  }
  EXPECT_EQ(heap_guard::allocation_count(), before);
}

// --- Bad arguments: each returns a Status whose message names the problem. -------------------

struct BadArgs : ::testing::Test {
  float a[64] = {};
  float b[64] = {};
  float c[64] = {};
  unsigned char scratch[1 << 16] = {};
  GemmShape s = make_shape(4, 4, 4, false, false);

  void expect_error(const GemmShape& shape, const float* pa, const float* pb, float* pc,
                    const GemmEpilogue& e, StatusCode code, const char* text) {
    const Status dispatched = f32_gemm(shape, pa, pb, pc, e, scratch, sizeof scratch);
    EXPECT_EQ(dispatched.code(), code) << dispatched.message();
    EXPECT_NE(std::strstr(dispatched.message(), text), nullptr) << dispatched.message();
    const Status scalar = f32_gemm_scalar(shape, pa, pb, pc, e);
    EXPECT_EQ(scalar.code(), code) << scalar.message();
    EXPECT_NE(std::strstr(scalar.message(), text), nullptr) << scalar.message();
  }
};

TEST_F(BadArgs, NonPositiveSizes) {
  for (int which = 0; which < 3; ++which) {
    GemmShape bad = s;
    (which == 0 ? bad.m : which == 1 ? bad.n : bad.k) = which == 1 ? -3 : 0;
    expect_error(bad, a, b, c, GemmEpilogue{}, StatusCode::kInvalidArgument,
                 "sizes must be positive");
  }
  EXPECT_EQ(f32_gemm_scratch_bytes(make_shape(0, 4, 4, false, false)), 0u);
}

TEST_F(BadArgs, LeadingDimensions) {
  GemmShape bad = s;
  bad.lda = 3;
  expect_error(bad, a, b, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "lda=3 < 4");
  bad = make_shape(5, 4, 4, true, false);
  bad.lda = 4;  // trans_a: lda >= m
  expect_error(bad, a, b, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "lda=4 < 5");
  bad = s;
  bad.ldb = 2;
  expect_error(bad, a, b, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "ldb=2 < 4");
  bad = make_shape(4, 4, 6, false, true);
  bad.ldb = 5;  // trans_b: ldb >= k
  expect_error(bad, a, b, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "ldb=5 < 6");
  bad = s;
  bad.ldc = 1;
  expect_error(bad, a, b, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "ldc=1 < n=4");
}

TEST_F(BadArgs, NullPointers) {
  expect_error(s, nullptr, b, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "a=null");
  expect_error(s, a, nullptr, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "b=null");
  expect_error(s, a, b, nullptr, GemmEpilogue{}, StatusCode::kInvalidArgument, "c=null");
}

TEST_F(BadArgs, OverlappingOperands) {
  expect_error(s, c + 8, b, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "C overlaps A");
  expect_error(s, a, c + 15, c, GemmEpilogue{}, StatusCode::kInvalidArgument, "C overlaps B");
  // Adjacent but disjoint is fine.
  EXPECT_TRUE(f32_gemm_scalar(s, c + 16, b, c, GemmEpilogue{}).ok());
  GemmEpilogue e;
  e.bias = c + 2;
  expect_error(s, a, b, c, e, StatusCode::kInvalidArgument, "bias (n=4) overlaps C");
  e = GemmEpilogue{};
  e.relu_mask = b;
  e.ldm = 3;
  expect_error(s, a, b, c, e, StatusCode::kInvalidArgument, "relu mask ldm=3 < n=4");
  e.relu_mask = c + 4;
  e.ldm = 4;
  expect_error(s, a, b, c, e, StatusCode::kInvalidArgument, "relu mask overlaps C");
}

TEST(GemmScratch, MissingOrTooSmall) {
  if (default_kernel_path() == KernelPath::kScalar) GTEST_SKIP() << "scalar path needs no scratch";
  PathScope scope(default_kernel_path(), 1);
  const GemmShape s = make_shape(40, 40, 40, false, false);
  std::vector<float> a(1600, 1.0f), b(1600, 1.0f), c(1600);
  const size_t need = f32_gemm_scratch_bytes(s);
  ASSERT_GT(need, 0u);
  Status status = f32_gemm(s, a.data(), b.data(), c.data(), GemmEpilogue{}, nullptr, need);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(status.message(), "scratch is null"), nullptr) << status.message();
  std::vector<unsigned char> small(100);
  status = f32_gemm(s, a.data(), b.data(), c.data(), GemmEpilogue{}, small.data(), small.size());
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(status.message(), "scratch has 100 B, need "), nullptr) << status.message();
  // The exact query suffices even from an unaligned pointer.
  std::vector<unsigned char> exact(need + 7);
  status = f32_gemm(s, a.data(), b.data(), c.data(), GemmEpilogue{}, exact.data() + 7, need);
  EXPECT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(c[0], 40.0f);
}

// The named shapes' leading dimensions, by hand: dense row-major operands.
TEST(GemmShapeNames, LeadingDimensionsOfDenseOperands) {
  const GemmShape nn = GemmShape::nn(3, 5, 7);  // A [3][7], B [7][5]
  EXPECT_EQ(nn.m, 3);
  EXPECT_EQ(nn.n, 5);
  EXPECT_EQ(nn.k, 7);
  EXPECT_FALSE(nn.trans_a);
  EXPECT_FALSE(nn.trans_b);
  EXPECT_EQ(nn.lda, 7);
  EXPECT_EQ(nn.ldb, 5);
  EXPECT_EQ(nn.ldc, 5);
  const GemmShape nt = GemmShape::nt(3, 5, 7);  // A [3][7], B stored [5][7]
  EXPECT_TRUE(nt.trans_b);
  EXPECT_FALSE(nt.trans_a);
  EXPECT_EQ(nt.lda, 7);
  EXPECT_EQ(nt.ldb, 7);
  EXPECT_EQ(nt.ldc, 5);
  const GemmShape tn = GemmShape::tn(3, 5, 7);  // A stored [7][3], B [7][5]
  EXPECT_TRUE(tn.trans_a);
  EXPECT_FALSE(tn.trans_b);
  EXPECT_EQ(tn.lda, 3);
  EXPECT_EQ(tn.ldb, 5);
  EXPECT_EQ(tn.ldc, 5);
  const GemmShape tt = GemmShape::packed(3, 5, 7, true, true);  // A [7][3], B [5][7]
  EXPECT_EQ(tt.lda, 3);
  EXPECT_EQ(tt.ldb, 7);
  EXPECT_EQ(tt.alpha, 1.0f);
  EXPECT_EQ(tt.beta, 0.0f);
}

}  // namespace
}  // namespace rls::kernels
