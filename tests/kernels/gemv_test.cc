// The matrix-vector product against a double evaluation of its definition, within the float
// bound of a k-term dot product, on every path, for 1, 2 and 3 workers (bit-identical), with and
// without the bias and the ReLU, on the DQN's shapes and a grid of ragged (n, k) around every
// path's vector and slice widths (4 .. 32 floats); the scalar reference f32_gemv_scalar within
// the same bound; and its argument errors.
//
// Tolerance. However the dot product is split into partial sums (4, 8 or 16 lanes, 2 or 4
// accumulators, then a tree; k order for the scalar loop), each of its k products passes through
// at most k + 5 roundings (Higham, Thm 3.1 for any summation order), so
// |computed - exact| <= gamma_{k+6} (sum |w||x| + |bias|), and a path and the scalar reference
// differ by at most twice that.
#include "kernels/gemv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "kernel_test_util.h"

namespace rls::kernels {
namespace {

using testing::kUnitRoundoff;
using testing::PathScope;
using testing::TestRng;

TEST(Gemv, MatchesTheDefinitionOnEveryPathAndWorkerCount) {
  std::vector<GemvShape> shapes = {
      {1, 1, 1},   {3, 5, 5},     {4, 16, 16},       {5, 17, 20},      {7, 31, 31},
      {9, 33, 40}, {4, 512, 512}, {512, 3136, 3136}, {13, 1000, 1003}, {1, 4095, 4096}};
  // Every n of 1..9 and 512 (one worker's band of 4 rows, several, a ragged last band) with every
  // k of the grid: below, at and past each path's vector (4, 8, 16) and slice (16, 32) widths,
  // and fc1's 3136; rows padded to ldw with NaN in half of them.
  for (int n : {1, 2, 3, 4, 5, 6, 7, 8, 9, 512}) {
    for (int k : {1, 3, 4, 7, 8, 9, 15, 16, 17, 31, 32, 33, 63, 65, 3136}) {
      if (n == 512 && k == 3136) continue;  // listed above
      shapes.push_back(GemvShape{n, k, k + (n + k) % 2 * 5});
    }
  }
  int case_index = 0;
  for (const GemvShape& s : shapes) {
    for (int variant = 0; variant < 4; ++variant) {
      SCOPED_TRACE(::testing::Message() << "n=" << s.n << " k=" << s.k << " variant " << variant);
      TestRng rng(static_cast<uint64_t>(++case_index));
      // Padding of each row is NaN: a kernel reading past k gives NaN.
      std::vector<float> w(static_cast<size_t>(s.n) * s.ldw, testing::quiet_nan());
      std::vector<float> x(s.k), bias(s.n);
      for (int j = 0; j < s.n; ++j)
        for (int p = 0; p < s.k; ++p)
          w[static_cast<size_t>(j) * s.ldw + p] = rng.uniform(-1, 1);
      testing::fill_uniform(rng, x);
      testing::fill_uniform(rng, bias);
      const bool relu = (variant & 1) != 0;
      const float* b = (variant & 2) != 0 ? bias.data() : nullptr;
      std::vector<double> exact(s.n), bound(s.n);
      const double n_round = s.k + 6;
      const double gamma = n_round * kUnitRoundoff / (1 - n_round * kUnitRoundoff);
      for (int j = 0; j < s.n; ++j) {
        double sum = b != nullptr ? b[j] : 0.0, mag = b != nullptr ? std::fabs(b[j]) : 0.0;
        for (int p = 0; p < s.k; ++p) {
          const double t = double{w[static_cast<size_t>(j) * s.ldw + p]} * x[p];
          sum += t;
          mag += std::fabs(t);
        }
        exact[j] = relu && !(sum > 0) ? 0.0 : sum;
        bound[j] = gamma * mag;
      }
      {
        std::vector<float> y(s.n + 1, 7.0f);
        ASSERT_TRUE(f32_gemv_scalar(s, w.data(), x.data(), b, relu, y.data()).ok());
        EXPECT_EQ(y[s.n], 7.0f) << "the reference wrote past n";
        for (int j = 0; j < s.n; ++j)
          ASSERT_LE(std::fabs(y[j] - exact[j]), bound[j]) << "reference, row " << j;
      }
      for (KernelPath path : testing::paths_under_test()) {
        SCOPED_TRACE(kernel_path_name(path));
        std::vector<float> one;
        for (int workers : {1, 2, 3}) {
          PathScope scope(path, workers);
          std::vector<float> y(s.n + 1, 7.0f);
          ASSERT_TRUE(f32_gemv(s, w.data(), x.data(), b, relu, y.data()).ok());
          EXPECT_EQ(y[s.n], 7.0f) << "wrote past n";
          y.pop_back();
          if (workers == 1) {
            one = y;
            for (int j = 0; j < s.n; ++j)
              ASSERT_LE(std::fabs(y[j] - exact[j]), bound[j]) << "row " << j;
          } else {
            EXPECT_TRUE(testing::same_bits(one, y)) << workers << " workers differ from 1";
          }
        }
      }
    }
  }
}

TEST(Gemv, ScalarReferenceIsTheSequentialSum) {
  const float w[] = {1, 2, 3, -1, -2, -3};
  const float x[] = {0.5f, 0.25f, 2};
  const float bias[] = {1, 0};
  float y[2];
  ASSERT_TRUE(f32_gemv_scalar(GemvShape{2, 3, 3}, w, x, bias, true, y).ok());
  EXPECT_EQ(y[0], 0.5f + 0.5f + 6 + 1);
  EXPECT_EQ(y[1], 0.0f);  // -7 through the ReLU
}

TEST(Gemv, BadArgumentsAreStatuses) {
  float v[4] = {};
  EXPECT_EQ(f32_gemv(GemvShape{0, 2, 2}, v, v, nullptr, false, v).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(f32_gemv(GemvShape{1, 3, 2}, v, v, nullptr, false, v).code(),
            StatusCode::kInvalidArgument);
  const Status null_w = f32_gemv(GemvShape{1, 2, 2}, nullptr, v, nullptr, false, v);
  EXPECT_EQ(null_w.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(null_w.message()).find("w=null"), std::string::npos) << null_w.message();
}

}  // namespace
}  // namespace rls::kernels
