// The int8 path and the direct (scratch-free) convolutions: the weight quantisation of
// kernels/quantize.h, the u8 x s8 convolution against an int64 reference (integer sums are exact,
// so the results must match to the bit), the int8-weight f32-activation layers against double
// loops, and the f32 direct convolutions against the scalar reference of conv2d.h.
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "kernels/conv2d.h"
#include "kernels/direct.h"
#include "kernels/quantize.h"
#include "tests/kernels/kernel_test_util.h"

namespace rls::kernels {
namespace {

using testing::TestRng;

// The epilogue exactly as documented, on an int64 sum.
float reference_epilogue(int64_t sum, float a_scale, float b_scale, const float* bias, int j,
                         bool relu) {
  float v = static_cast<float>(sum) * (a_scale * b_scale);
  if (bias != nullptr) v += bias[j];
  if (relu && !(v > 0)) v = 0;
  return v;
}

TEST(U8S8Dot, LargestKDoesNotOverflow) {
  std::vector<uint8_t> a(kS8DotMaxK, 255);
  std::vector<int8_t> b(kS8DotMaxK, -127);
  EXPECT_EQ(u8s8_dot(a.data(), b.data(), kS8DotMaxK), -255 * 127 * kS8DotMaxK);
  std::fill(b.begin(), b.end(), int8_t{127});
  EXPECT_EQ(u8s8_dot(a.data(), b.data(), kS8DotMaxK), 255 * 127 * kS8DotMaxK);
}

TEST(Quantize, RowsAreSymmetricPerChannel) {
  const float w[2 * 4] = {0.5f, -1.0f, 0.25f, 0.0f,   // max |w| 1.0
                          0.0f, 0.0f,  0.0f,  0.0f};  // all zero
  int8_t q[8];
  float scales[2];
  ASSERT_TRUE(s8_quantize_rows(2, 4, w, q, scales).ok());
  EXPECT_EQ(scales[0], 1.0f / 127.0f);
  EXPECT_EQ(q[1], -127);
  EXPECT_EQ(q[0], 64);  // 63.5 rounds to even
  EXPECT_EQ(q[2], 32);
  EXPECT_EQ(q[3], 0);
  EXPECT_EQ(scales[1], 1.0f);
  for (int i = 4; i < 8; ++i)
    EXPECT_EQ(q[i], 0);
  const float nan[1] = {std::nanf("")};
  EXPECT_FALSE(s8_quantize_rows(1, 1, nan, q, scales).ok());
  EXPECT_FALSE(s8_quantize_rows(0, 1, w, q, scales).ok());
}

TEST(Quantize, RandomRowsStayWithinHalfAStep) {
  TestRng rng(8);
  std::vector<float> w(37 * 51);
  for (auto& v : w)
    v = rng.uniform(-3, 3);
  std::vector<int8_t> q(w.size());
  std::vector<float> scales(37);
  ASSERT_TRUE(s8_quantize_rows(37, 51, w.data(), q.data(), scales.data()).ok());
  for (int r = 0; r < 37; ++r) {
    int max_q = 0;
    for (int c = 0; c < 51; ++c) {
      const size_t i = static_cast<size_t>(r) * 51 + c;
      EXPECT_LE(std::fabs(w[i] - scales[r] * q[i]), 0.5f * scales[r] * 1.0001f);
      EXPECT_NE(q[i], -128);
      max_q = std::max(max_q, std::abs(static_cast<int>(q[i])));
    }
    EXPECT_EQ(max_q, 127);  // the row's largest magnitude lands on the end of the range
  }
}

Conv2dShape random_conv(TestRng& rng) {
  Conv2dShape s;
  s.batch = rng.uniform_int(1, 2);
  s.kernel_h = s.kernel_w = rng.uniform_int(1, 5);
  s.stride = rng.uniform_int(1, 4);
  s.in_h = s.kernel_h + rng.uniform_int(0, 12);
  s.in_w = s.kernel_w + rng.uniform_int(0, 12);
  s.in_c = rng.uniform_int(1, 9);
  s.out_c = rng.uniform_int(1, 11);
  return s;
}

TEST(DirectConv, F32MatchesTheScalarReference) {
  TestRng rng(13);
  for (int trial = 0; trial < 120; ++trial) {
    Conv2dShape s = trial == 0 ? Conv2dShape{1, 84, 84, 1, 32, 8, 8, 4, 0} : random_conv(rng);
    std::vector<float> in(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c);
    std::vector<uint8_t> in_u8(in.size());
    std::vector<float> w(static_cast<size_t>(s.out_c) * s.patch()), bias(s.out_c);
    for (size_t i = 0; i < in.size(); ++i) {
      in_u8[i] = static_cast<uint8_t>(rng.uniform_int(0, 255));
      in[i] = in_u8[i] * (1.0f / 255.0f);
    }
    for (auto& v : w)
      v = rng.uniform(-1, 1);
    for (auto& v : bias)
      v = rng.uniform(-1, 1);
    const size_t out_count = static_cast<size_t>(s.batch) * s.out_h() * s.out_w() * s.out_c;
    std::vector<float> want(out_count), got(out_count), got_u8(out_count);
    const bool relu = trial % 2 == 1;
    ASSERT_TRUE(
        f32_conv2d_forward_scalar(s, in.data(), w.data(), bias.data(), relu, want.data()).ok());
    ASSERT_TRUE(f32_conv2d_direct(s, in.data(), w.data(), bias.data(), relu, got.data()).ok());
    ASSERT_TRUE(f32_conv2d_direct_u8(s, in_u8.data(), 1.0f / 255.0f, w.data(), bias.data(), relu,
                                     got_u8.data())
                    .ok());
    // Both sum patch() products of magnitude <= 1 in float: |error| <= 2 * patch * u * sum|.|,
    // bounded by patch + 1 here (u = 2^-24), plus the u8 path's one rounding of the scale.
    const double bound = 4.0 * (s.patch() + 1) * (s.patch() + 1) * testing::kUnitRoundoff + 1e-6;
    for (size_t i = 0; i < out_count; ++i) {
      ASSERT_NEAR(got[i], want[i], bound) << trial;
      ASSERT_NEAR(got_u8[i], want[i], bound) << trial;
    }
  }
}

TEST(DirectConv, S8MatchesAnInt64Reference) {
  TestRng rng(17);
  for (int trial = 0; trial < 120; ++trial) {
    Conv2dShape s = trial == 0 ? Conv2dShape{1, 20, 20, 32, 64, 4, 4, 2, 0} : random_conv(rng);
    std::vector<uint8_t> in(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c);
    std::vector<int8_t> w(static_cast<size_t>(s.out_c) * s.patch());
    std::vector<float> scales(s.out_c), bias(s.out_c);
    for (auto& v : in)
      v = static_cast<uint8_t>(rng.uniform_int(0, 255));
    for (auto& v : w)
      v = static_cast<int8_t>(rng.uniform_int(-127, 127));
    for (auto& v : scales)
      v = rng.uniform(1e-4f, 1e-2f);
    for (auto& v : bias)
      v = rng.uniform(-1, 1);
    const float in_scale = rng.uniform(1e-3f, 1e-1f);
    const bool relu = trial % 2 == 0;
    const int oh = s.out_h(), ow = s.out_w();
    std::vector<float> got(static_cast<size_t>(s.batch) * oh * ow * s.out_c);
    ASSERT_TRUE(s8_conv2d_direct(s, in.data(), in_scale, w.data(), scales.data(), bias.data(), relu,
                                 got.data())
                    .ok());
    for (int b = 0; b < s.batch; ++b)
      for (int oy = 0; oy < oh; ++oy)
        for (int ox = 0; ox < ow; ++ox)
          for (int oc = 0; oc < s.out_c; ++oc) {
            int64_t sum = 0;
            for (int ky = 0; ky < s.kernel_h; ++ky)
              for (int kx = 0; kx < s.kernel_w; ++kx)
                for (int ic = 0; ic < s.in_c; ++ic) {
                  const size_t x =
                      ((static_cast<size_t>(b) * s.in_h + oy * s.stride + ky) * s.in_w +
                       ox * s.stride + kx) *
                          s.in_c +
                      ic;
                  const size_t k =
                      ((static_cast<size_t>(oc) * s.kernel_h + ky) * s.kernel_w + kx) * s.in_c + ic;
                  sum += int64_t{in[x]} * w[k];
                }
            const size_t at = ((static_cast<size_t>(b) * oh + oy) * ow + ox) * s.out_c + oc;
            ASSERT_EQ(got[at], reference_epilogue(sum, in_scale, scales[oc], bias.data(), oc, relu))
                << trial;
          }
  }
}

// int8 weights on f32 activations: against a double loop over the dequantised weights.
TEST(DirectConv, S8WeightsOnF32ActivationsMatchADoubleReference) {
  TestRng rng(19);
  for (int trial = 0; trial < 120; ++trial) {
    Conv2dShape s = trial == 0 ? Conv2dShape{1, 20, 20, 32, 64, 4, 4, 2, 0} : random_conv(rng);
    std::vector<float> in(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c);
    std::vector<int8_t> w(static_cast<size_t>(s.out_c) * s.patch());
    std::vector<float> scales(s.out_c), bias(s.out_c);
    for (auto& v : in)
      v = rng.uniform(0, 1);
    for (auto& v : w)
      v = static_cast<int8_t>(rng.uniform_int(-127, 127));
    for (auto& v : scales)
      v = rng.uniform(1e-4f, 1e-2f);
    for (auto& v : bias)
      v = rng.uniform(-1, 1);
    const bool relu = trial % 2 == 0;
    const int oh = s.out_h(), ow = s.out_w();
    std::vector<float> got(static_cast<size_t>(s.batch) * oh * ow * s.out_c);
    ASSERT_TRUE(
        s8w_conv2d_direct(s, in.data(), w.data(), scales.data(), bias.data(), relu, got.data())
            .ok());
    for (int b = 0; b < s.batch; ++b)
      for (int oy = 0; oy < oh; ++oy)
        for (int ox = 0; ox < ow; ++ox)
          for (int oc = 0; oc < s.out_c; ++oc) {
            double sum = 0, magnitude = 0;
            for (int ky = 0; ky < s.kernel_h; ++ky)
              for (int kx = 0; kx < s.kernel_w; ++kx)
                for (int ic = 0; ic < s.in_c; ++ic) {
                  const size_t x =
                      ((static_cast<size_t>(b) * s.in_h + oy * s.stride + ky) * s.in_w +
                       ox * s.stride + kx) *
                          s.in_c +
                      ic;
                  const size_t k =
                      ((static_cast<size_t>(oc) * s.kernel_h + ky) * s.kernel_w + kx) * s.in_c + ic;
                  sum += double{in[x]} * w[k];
                  magnitude += std::fabs(double{in[x]} * w[k]);
                }
            double want = sum * scales[oc] + bias[oc];
            if (relu && !(want > 0)) want = 0;
            const size_t at = ((static_cast<size_t>(b) * oh + oy) * ow + ox) * s.out_c + oc;
            // patch() + 2 float roundings of partial sums bounded by the magnitude of the sum.
            const double bound = (s.patch() + 3.0) * testing::kUnitRoundoff *
                                     (magnitude * scales[oc] + std::fabs(bias[oc])) +
                                 1e-7;
            ASSERT_NEAR(got[at], want, bound) << trial;
          }
  }
}

TEST(DenseDirect, S8WeightsOnF32ActivationsMatchADoubleReference) {
  TestRng rng(23);
  for (int trial = 0; trial < 40; ++trial) {
    const int batch = rng.uniform_int(1, 3), in = trial == 0 ? 3136 : rng.uniform_int(1, 700),
              out = rng.uniform_int(1, 20);
    std::vector<float> x(static_cast<size_t>(batch) * in), scales(out), bias(out),
        y(static_cast<size_t>(batch) * out);
    std::vector<int8_t> w(static_cast<size_t>(out) * in);
    for (auto& v : x)
      v = rng.uniform(-1, 1);
    for (auto& v : w)
      v = static_cast<int8_t>(rng.uniform_int(-127, 127));
    for (auto& v : scales)
      v = rng.uniform(1e-4f, 1e-2f);
    for (auto& v : bias)
      v = rng.uniform(-1, 1);
    const bool relu = trial % 2 == 1;
    ASSERT_TRUE(s8w_dense_direct(batch, in, out, x.data(), w.data(), scales.data(), bias.data(),
                                 relu, y.data())
                    .ok());
    for (int b = 0; b < batch; ++b)
      for (int o = 0; o < out; ++o) {
        double sum = 0, magnitude = 0;
        for (int i = 0; i < in; ++i) {
          const double p = static_cast<double>(w[static_cast<size_t>(o) * in + i]) *
                           x[static_cast<size_t>(b) * in + i];
          sum += p;
          magnitude += std::fabs(p);
        }
        double want = sum * scales[o] + bias[o];
        if (relu && !(want > 0)) want = 0;
        ASSERT_NEAR(
            y[static_cast<size_t>(b) * out + o], want,
            (in + 3.0) * testing::kUnitRoundoff * (magnitude * scales[o] + std::fabs(bias[o])) +
                1e-7)
            << trial;
      }
  }
  float x[4] = {}, scale = 1, y[1] = {};
  int8_t w[4] = {};
  EXPECT_FALSE(s8w_dense_direct(1, 4, 1, x, w, nullptr, nullptr, false, y).ok());
  EXPECT_FALSE(s8w_dense_direct(1, 0, 1, x, w, &scale, nullptr, false, y).ok());
  EXPECT_TRUE(s8w_dense_direct(1, 4, 1, x, w, &scale, nullptr, false, y).ok());
}

TEST(DirectConv, PaddingAndNullsAreStatuses) {
  Conv2dShape s{1, 4, 4, 1, 1, 3, 3, 1, 1};
  float in[16] = {}, w[9] = {}, out[16] = {};
  EXPECT_EQ(f32_conv2d_direct(s, in, w, nullptr, false, out).code(), StatusCode::kUnimplemented);
  s.pad = 0;
  EXPECT_TRUE(f32_conv2d_direct(s, in, w, nullptr, false, out).ok());
  EXPECT_FALSE(f32_conv2d_direct(s, nullptr, w, nullptr, false, out).ok());
  uint8_t in8[16] = {};
  int8_t w8[9] = {};
  EXPECT_FALSE(s8_conv2d_direct(s, in8, 1, w8, nullptr, nullptr, false, out).ok());
  EXPECT_FALSE(s8w_conv2d_direct(s, in, w8, nullptr, nullptr, false, out).ok());
  EXPECT_FALSE(f32_dense_direct(0, 1, 1, in, w, nullptr, false, out).ok());
}

TEST(DenseDirect, MatchesADoubleReference) {
  TestRng rng(21);
  for (int trial = 0; trial < 40; ++trial) {
    const int batch = rng.uniform_int(1, 3), in = rng.uniform_int(1, 700),
              out = rng.uniform_int(1, 20);
    std::vector<float> x(static_cast<size_t>(batch) * in), w(static_cast<size_t>(out) * in),
        bias(out), y(static_cast<size_t>(batch) * out);
    for (auto& v : x)
      v = rng.uniform(-1, 1);
    for (auto& v : w)
      v = rng.uniform(-1, 1);
    for (auto& v : bias)
      v = rng.uniform(-1, 1);
    ASSERT_TRUE(
        f32_dense_direct(batch, in, out, x.data(), w.data(), bias.data(), false, y.data()).ok());
    for (int b = 0; b < batch; ++b)
      for (int o = 0; o < out; ++o) {
        double sum = bias[o];
        for (int i = 0; i < in; ++i)
          sum += double{w[static_cast<size_t>(o) * in + i]} * x[static_cast<size_t>(b) * in + i];
        // in + 1 float additions of terms <= 1: |error| <= (in + 1)^2 u.
        ASSERT_NEAR(y[static_cast<size_t>(b) * out + o], sum,
                    (in + 1.0) * (in + 1.0) * testing::kUnitRoundoff + 1e-6);
      }
  }
}

}  // namespace
}  // namespace rls::kernels
