// The GEMM with centred RMSProp fused into its epilogue (GemmFusedRmsProp) against the unfused
// computation it replaces: the same path's GEMM into C, then f32_centred_rmsprop_step over each
// row of C. The sums are the same in the same order, so parameters and both state arrays must be
// bit-identical, on every path and for 1, 2 and 3 workers; padding past n must be left alone.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "gemm_test_util.h"
#include "kernel_test_util.h"
#include "kernels/elementwise.h"
#include "kernels/gemm.h"
#include "kernels/kernel_path.h"
#include "runtime/heap_guard.h"

namespace rls::kernels {
namespace {

using gemm_testing::GemmCase;
using gemm_testing::GemmData;
using gemm_testing::make_shape;
using testing::PathScope;
using testing::TestRng;

constexpr float kPadSentinel = -777.0f;
constexpr float kLearningRate = 0.00025f;
constexpr float kRho = 0.95f;
constexpr float kEpsilon = 0.01f;

// Parameters and centred-RMSProp state laid out m x n with leading dimension ld, the padding past
// n holding a sentinel.
struct State {
  std::vector<float> p, g, g2;
  int ld = 0;

  State(int m, int n, int pad, TestRng& rng) : ld(n + pad) {
    const size_t size = static_cast<size_t>(m) * ld;
    p.assign(size, kPadSentinel);
    g.assign(size, kPadSentinel);
    g2.assign(size, kPadSentinel);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < n; ++j) {
        const size_t at = static_cast<size_t>(i) * ld + j;
        p[at] = rng.uniform(-1, 1);
        g[at] = rng.uniform(-0.1f, 0.1f);
        // g2 >= g^2, as the running averages keep it, plus a few exact zeros of a fresh state.
        g2[at] = (i + j) % 11 == 0 ? 0.0f : g[at] * g[at] + rng.uniform(0.0f, 0.05f);
        if ((i + j) % 11 == 0) g[at] = 0.0f;
      }
    }
  }

  GemmFusedRmsProp fused() {
    GemmFusedRmsProp u;
    u.parameters = p.data();
    u.mean_gradient = g.data();
    u.mean_squared_gradient = g2.data();
    u.ld = ld;
    u.learning_rate = kLearningRate;
    u.rho = kRho;
    u.epsilon = kEpsilon;
    return u;
  }
};

std::vector<unsigned char> scratch_for(const GemmShape& shape) {
  return std::vector<unsigned char>(f32_gemm_scratch_bytes(shape) + 5);
}

// The unfused computation: the GEMM into C, then the optimiser's step over each row.
State unfused(const GemmCase& gc, const GemmData& d, const State& before, KernelPath path,
              int workers) {
  PathScope scope(path, workers);
  std::vector<float> c = d.c;
  std::vector<unsigned char> scratch = scratch_for(gc.shape);
  EXPECT_TRUE(f32_gemm(gc.shape, d.a.data(), d.b.data(), c.data(), d.epilogue(gc),
                       scratch.data() + 5, scratch.size() - 5)
                  .ok());
  State s = before;
  for (int i = 0; i < gc.shape.m; ++i) {
    const size_t at = static_cast<size_t>(i) * s.ld;
    EXPECT_TRUE(f32_centred_rmsprop_step(static_cast<size_t>(gc.shape.n), kLearningRate, kRho,
                                         kEpsilon, s.p.data() + at,
                                         c.data() + static_cast<size_t>(i) * gc.shape.ldc,
                                         s.g.data() + at, s.g2.data() + at)
                    .ok());
  }
  return s;
}

State fused(const GemmCase& gc, const GemmData& d, const State& before, KernelPath path,
            int workers) {
  PathScope scope(path, workers);
  std::vector<float> c = d.c;
  std::vector<unsigned char> scratch = scratch_for(gc.shape);
  State s = before;
  const GemmFusedRmsProp update = s.fused();
  GemmEpilogue e = d.epilogue(gc);
  e.rmsprop = &update;
  const Status status = f32_gemm(gc.shape, d.a.data(), d.b.data(), c.data(), e, scratch.data() + 5,
                                 scratch.size() - 5);
  EXPECT_TRUE(status.ok()) << status.message();
  return s;
}

void expect_same(const State& want, const State& got, const char* what) {
  EXPECT_TRUE(testing::same_bits(want.p, got.p)) << what << ": parameters";
  EXPECT_TRUE(testing::same_bits(want.g, got.g)) << what << ": mean gradient";
  EXPECT_TRUE(testing::same_bits(want.g2, got.g2)) << what << ": mean squared gradient";
}

void check_fused(const GemmCase& gc, int pad, uint64_t seed) {
  SCOPED_TRACE(gemm_testing::describe(gc));
  TestRng rng(seed);
  const GemmData d(gc, rng);
  const State before(gc.shape.m, gc.shape.n, pad, rng);
  for (KernelPath path : testing::paths_under_test()) {
    SCOPED_TRACE(kernel_path_name(path));
    const State want = unfused(gc, d, before, path, 1);
    // The update must have moved most parameters (ReLU and the mask zero up to about half the
    // gradients), or the comparison below would be of two unchanged arrays.
    size_t moved = 0;
    for (size_t i = 0; i < want.p.size(); ++i)
      moved += want.p[i] != before.p[i];
    EXPECT_GT(moved, want.p.size() / 4);
    for (int workers = 1; workers <= 3; ++workers) {
      const std::string what = std::to_string(workers) + " worker(s)";
      expect_same(want, fused(gc, d, before, path, workers), what.c_str());
    }
  }
}

// fc1's weight gradient at batch 32 (the product the training step fuses), out.dW, and the
// shapes around the blocked path's choices: C^T blocking (m < 64, n >= 2m), several k blocks
// (k > 256 or 320: the last block then reads C), beta != 0 (reads C too), tiles cut by the edge,
// the epilogue's bias, ReLU and mask before the update, and padded leading dimensions.
TEST(GemmFusedRmsProp, MatchesTheGemmThenTheOptimiserStep) {
  struct Case {
    int m, n, k;
    bool trans_a, trans_b;
    int pad;
    float beta;
    bool bias, relu, mask;
  };
  const Case cases[] = {
      {512, 3136, 32, true, false, 0, 0.0f, false, false, false},  // fc1.dW
      {4, 512, 32, true, false, 0, 0.0f, false, false, false},     // out.dW
      {32, 512, 32, true, false, 3, 0.0f, false, false, false},    // C^T blocking
      {48, 100, 40, false, true, 1, 0.0f, true, true, false},
      {37, 61, 577, true, false, 2, 0.0f, false, false, true},     // three k blocks
      {130, 45, 330, false, false, 0, 1.0f, false, false, false},  // beta, two k blocks
      {13, 29, 5, false, false, 0, -0.5f, true, false, true},
      {1, 1, 1, false, false, 0, 0.0f, false, false, false},
      {205, 513, 17, true, true, 5, 0.0f, false, true, false},
  };
  uint64_t seed = 100;
  for (const Case& c : cases) {
    GemmCase gc;
    gc.shape = make_shape(c.m, c.n, c.k, c.trans_a, c.trans_b, c.pad);
    gc.shape.beta = c.beta;
    gc.bias = c.bias;
    gc.relu = c.relu;
    gc.mask = c.mask;
    check_fused(gc, c.pad, seed++);
  }
}

TEST(GemmFusedRmsProp, DoesNotAllocate) {
  GemmCase gc;
  gc.shape = make_shape(96, 200, 32, true, false);
  TestRng rng(4);
  const GemmData d(gc, rng);
  State s(gc.shape.m, gc.shape.n, 0, rng);
  const GemmFusedRmsProp update = s.fused();
  GemmEpilogue e;
  e.rmsprop = &update;
  PathScope scope(default_kernel_path(), 2);
  std::vector<float> c = d.c;
  std::vector<unsigned char> scratch = scratch_for(gc.shape);
  const uint64_t before = heap_guard::allocation_count();
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(
        f32_gemm(gc.shape, d.a.data(), d.b.data(), c.data(), e, scratch.data(), scratch.size())
            .ok());
  }
  EXPECT_EQ(heap_guard::allocation_count(), before);
}

// Bad update arrays: each refused with a message naming the problem, by the dispatched GEMM and
// the reference alike, and nothing written.
TEST(GemmFusedRmsProp, RefusesBadArrays) {
  const GemmShape shape = make_shape(4, 4, 4, false, false);
  std::vector<float> a(16, 1.0f), b(16, 1.0f), c(16, 0.0f);
  std::vector<float> p(16, 1.0f), g(16, 0.0f), g2(16, 0.0f);
  std::vector<unsigned char> scratch = scratch_for(shape);
  auto expect_error = [&](const GemmFusedRmsProp& u, const char* text) {
    GemmEpilogue e;
    e.rmsprop = &u;
    const std::vector<float> p_before = p;
    const Status dispatched =
        f32_gemm(shape, a.data(), b.data(), c.data(), e, scratch.data(), scratch.size());
    EXPECT_EQ(dispatched.code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(std::strstr(dispatched.message(), text), nullptr) << dispatched.message();
    const Status reference = f32_gemm_scalar(shape, a.data(), b.data(), c.data(), e);
    EXPECT_EQ(reference.code(), StatusCode::kInvalidArgument) << text;
    EXPECT_NE(std::strstr(reference.message(), text), nullptr) << reference.message();
    EXPECT_TRUE(testing::same_bits(p_before, p)) << text;
  };
  GemmFusedRmsProp good;
  good.parameters = p.data();
  good.mean_gradient = g.data();
  good.mean_squared_gradient = g2.data();
  good.ld = 4;
  good.learning_rate = kLearningRate;
  good.rho = kRho;
  good.epsilon = kEpsilon;

  GemmFusedRmsProp u = good;
  u.mean_gradient = nullptr;
  expect_error(u, "needs parameters and both state arrays");
  u = good;
  u.ld = 3;
  expect_error(u, "ld=3 < n=4");
  u = good;
  u.mean_squared_gradient = g.data();
  expect_error(u, "mean gradient overlaps mean squared gradient");
  u = good;
  u.parameters = c.data();
  expect_error(u, "parameters overlaps C");
  u = good;
  u.mean_gradient = a.data() + 8;
  expect_error(u, "mean gradient overlaps A");
  u = good;
  u.mean_squared_gradient = b.data();
  expect_error(u, "mean squared gradient overlaps B");
}

}  // namespace
}  // namespace rls::kernels
