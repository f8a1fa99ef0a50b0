// The int16-activation layers (kernels/direct_s16.h) and their quantisation (kernels/quantize.h):
// the scalar reference against the test's own int64 loops (exact sums, so equal to the bit), then
// every path this CPU and build run against the reference, bit for bit, on random and ragged
// shapes, the DQN's four layers among them. (The Cortex-M DSP path is checked the same way on the
// device: tools/firmware compares it with the scalar path.)
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "kernels/direct_s16.h"
#include "kernels/kernel_path.h"
#include "kernels/quantize.h"
#include "tests/kernels/kernel_test_util.h"

namespace rls::kernels {
namespace {

using testing::TestRng;

TEST(S16ActivationMax, KeepsEveryInt32SumExact) {
  // Hand-computed: floor(2147483647 / (127 k)), at most 32767.
  EXPECT_EQ(s16_activation_max(1), 32767);
  EXPECT_EQ(s16_activation_max(516), 32767);  // 2147483647 / 65532 = 32770.1
  EXPECT_EQ(s16_activation_max(517), 32706);  // / 65659 = 32706.9
  EXPECT_EQ(s16_activation_max(576), 29356);  // / 73152 = 29356.6
  EXPECT_EQ(s16_activation_max(3136), 5392);  // / 398272 = 5392.1
  for (int k : {1, 64, 512, 576, 3136, 66000}) {
    const int64_t worst = int64_t{k} * 127 * s16_activation_max(k);
    EXPECT_LE(worst, int64_t{2147483647}) << k;
    if (s16_activation_max(k) < 32767) {
      EXPECT_GT(int64_t{k} * 127 * (s16_activation_max(k) + 1), int64_t{2147483647}) << k;
    }
  }
}

TEST(S16Quantize, HandValues) {
  const float y[6] = {0.0f, 1.0f, -0.5f, 0.125f, 0.004f, 0.006f};
  int16_t q[6];
  float scale = 0;
  ASSERT_TRUE(s16_quantize_dynamic(6, y, 100, q, &scale).ok());
  EXPECT_EQ(scale, 0.01f);
  // trunc(|y| * 100 + 0.5) with the sign: 12.5 rounds away from zero, 0.4 to 0, 0.6 to 1.
  const int16_t want[6] = {0, 100, -50, 13, 0, 1};
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(q[i], want[i]) << i;
  const float zeros[3] = {0, -0.0f, 0};
  ASSERT_TRUE(s16_quantize_dynamic(3, zeros, 7, q, &scale).ok());
  EXPECT_EQ(scale, 1.0f);
  EXPECT_EQ(q[0] | q[1] | q[2], 0);
  const float bad[2] = {1.0f, std::nanf("")};
  EXPECT_EQ(s16_quantize_dynamic(2, bad, 7, q, &scale).code(), StatusCode::kInvalidArgument);
  const float inf[1] = {INFINITY};
  EXPECT_FALSE(s16_quantize_dynamic(1, inf, 7, q, &scale).ok());
  EXPECT_FALSE(s16_quantize_dynamic(1, y, 0, q, &scale).ok());
  EXPECT_FALSE(s16_quantize_dynamic(1, y, 32768, q, &scale).ok());
  EXPECT_FALSE(s16_quantize_dynamic(0, y, 7, q, &scale).ok());
}

TEST(S16Quantize, RandomTensorsStayWithinHalfAStep) {
  TestRng rng(31);
  for (int trial = 0; trial < 50; ++trial) {
    const int count = rng.uniform_int(1, 3000);
    const int q_max = trial % 2 == 0 ? 32767 : rng.uniform_int(1, 32767);
    const float range = std::ldexp(1.0f, rng.uniform_int(-20, 20));
    std::vector<float> y(count);
    // Two thirds of the tensors post-ReLU (no negative values), the rest of both signs.
    for (auto& v : y)
      v = trial % 3 == 0 ? rng.uniform(-range, range) : rng.uniform(0, range);
    std::vector<int16_t> q(count);
    float scale = 0;
    ASSERT_TRUE(s16_quantize_dynamic(count, y.data(), q_max, q.data(), &scale).ok());
    float m = 0;
    for (float v : y)
      if (std::fabs(v) > m) m = std::fabs(v);
    int largest = 0;
    for (int i = 0; i < count; ++i) {
      ASSERT_LE(std::abs(int{q[i]}), q_max);
      largest = std::max(largest, std::abs(int{q[i]}));
      // Half a step, plus the float roundings of |y| * (q_max / m) (a few ulps of q_max).
      ASSERT_LE(std::fabs(y[i] - double{scale} * q[i]),
                0.5 * scale + 4e-7 * q_max * double{scale} + 1e-30)
          << trial << " " << i;
    }
    if (m > 0) {
      EXPECT_EQ(largest, q_max) << trial;  // the largest magnitude uses the whole range
    }
  }
}

Conv2dShape random_conv(TestRng& rng) {
  Conv2dShape s;
  s.batch = rng.uniform_int(1, 2);
  s.kernel_h = s.kernel_w = rng.uniform_int(1, 5);
  s.stride = rng.uniform_int(1, 4);
  s.in_h = s.kernel_h + rng.uniform_int(0, 12);
  s.in_w = s.kernel_w + rng.uniform_int(0, 12);
  s.in_c = rng.uniform_int(1, 40);
  s.out_c = rng.uniform_int(1, 70);
  return s;
}

struct ConvCase {
  Conv2dShape s;
  std::vector<int16_t> in;
  std::vector<int8_t> w;
  std::vector<float> scales, bias;
  float in_scale = 0;
  bool relu = false;
};

ConvCase make_conv(TestRng& rng, const Conv2dShape& s, bool overflowing) {
  ConvCase c;
  c.s = s;
  c.in.resize(static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c);
  c.w.resize(static_cast<size_t>(s.out_c) * s.patch());
  const int q_max = s16_activation_max(s.patch());
  for (auto& v : c.in)
    v = static_cast<int16_t>(overflowing ? 32767 : rng.uniform_int(-q_max, q_max));
  for (auto& v : c.w)
    v = static_cast<int8_t>(overflowing ? 127 : rng.uniform_int(-127, 127));
  c.scales.resize(s.out_c);
  c.bias.resize(s.out_c);
  for (auto& v : c.scales)
    v = rng.uniform(1e-6f, 1e-3f);
  for (auto& v : c.bias)
    v = rng.uniform(-1, 1);
  c.in_scale = rng.uniform(1e-4f, 1e-2f);
  c.relu = rng.uniform_int(0, 1) == 1;
  return c;
}

std::vector<float> run_conv(const ConvCase& c) {
  std::vector<float> out(static_cast<size_t>(c.s.batch) * c.s.out_h() * c.s.out_w() * c.s.out_c);
  std::vector<uint64_t> scratch(s16_conv2d_direct_scratch_bytes(c.s) / 8 + 1);
  EXPECT_TRUE(s16_conv2d_direct(c.s, c.in.data(), c.in_scale, c.w.data(), c.scales.data(),
                                c.bias.data(), c.relu, out.data(), scratch.data(),
                                scratch.size() * 8)
                  .ok());
  return out;
}

const Conv2dShape kDqnConvs[3] = {
    {1, 84, 84, 1, 32, 8, 8, 4, 0}, {1, 20, 20, 32, 64, 4, 4, 2, 0}, {1, 9, 9, 64, 64, 3, 3, 1, 0}};

TEST(S16Conv, ReferenceIsTheInt64Definition) {
  TestRng rng(41);
  for (int trial = 0; trial < 60; ++trial) {
    const ConvCase c = make_conv(rng, trial < 3 ? kDqnConvs[trial] : random_conv(rng), false);
    const Conv2dShape& s = c.s;
    std::vector<float> got(static_cast<size_t>(s.batch) * s.out_h() * s.out_w() * s.out_c);
    s16_conv2d_direct_reference(s, c.in.data(), c.in_scale, c.w.data(), c.scales.data(),
                                c.bias.data(), c.relu, got.data());
    for (int b = 0; b < s.batch; ++b)
      for (int oy = 0; oy < s.out_h(); ++oy)
        for (int ox = 0; ox < s.out_w(); ++ox)
          for (int oc = 0; oc < s.out_c; ++oc) {
            int64_t sum = 0;
            for (int ky = 0; ky < s.kernel_h; ++ky)
              for (int kx = 0; kx < s.kernel_w; ++kx)
                for (int ic = 0; ic < s.in_c; ++ic)
                  sum +=
                      int64_t{
                          c.in[((static_cast<size_t>(b) * s.in_h + oy * s.stride + ky) * s.in_w +
                                ox * s.stride + kx) *
                                   s.in_c +
                               ic]} *
                      c.w[((static_cast<size_t>(oc) * s.kernel_h + ky) * s.kernel_w + kx) * s.in_c +
                          ic];
            ASSERT_LT(std::llabs(sum), int64_t{1} << 31);
            float want = static_cast<float>(sum) * (c.in_scale * c.scales[oc]) + c.bias[oc];
            if (c.relu && !(want > 0)) want = 0;
            const size_t at =
                ((static_cast<size_t>(b) * s.out_h() + oy) * s.out_w() + ox) * s.out_c + oc;
            ASSERT_EQ(got[at], want) << trial;
          }
  }
}

TEST(S16Conv, EveryPathGivesTheReferenceBits) {
  TestRng rng(43);
  for (int trial = 0; trial < 150; ++trial) {
    // The DQN's three convolutions, random ragged shapes, and inputs past the exact range (whose
    // wrapped sums must still agree).
    const bool overflowing = trial % 25 == 24;
    const ConvCase c = make_conv(
        rng, trial < 3 ? kDqnConvs[trial] : (overflowing ? kDqnConvs[2] : random_conv(rng)),
        overflowing);
    std::vector<float> want(c.s.batch * static_cast<size_t>(c.s.out_h()) * c.s.out_w() * c.s.out_c);
    s16_conv2d_direct_reference(c.s, c.in.data(), c.in_scale, c.w.data(), c.scales.data(),
                                c.bias.data(), c.relu, want.data());
    for (KernelPath path : testing::paths_under_test()) {
      testing::PathScope scope(path, 1);
      ASSERT_TRUE(testing::same_bits(run_conv(c), want))
          << kernel_path_name(path) << " trial " << trial;
    }
  }
}

TEST(S16Dense, EveryPathGivesTheInt64DefinitionBits) {
  TestRng rng(47);
  for (int trial = 0; trial < 120; ++trial) {
    const bool dqn = trial < 2, overflowing = trial % 30 == 29;
    const int batch = dqn ? 1 : rng.uniform_int(1, 3);
    const int in = trial == 0 ? 3136 : (trial == 1 || overflowing ? 512 : rng.uniform_int(1, 700));
    const int out = trial == 0 ? 512 : (trial == 1 ? 4 : rng.uniform_int(1, 150));
    const int q_max = s16_activation_max(in);
    std::vector<int16_t> x(static_cast<size_t>(batch) * in);
    std::vector<int8_t> w(static_cast<size_t>(out) * in);
    std::vector<float> scales(out), bias(out), want(static_cast<size_t>(batch) * out);
    for (auto& v : x)
      v = static_cast<int16_t>(overflowing ? -32767 : rng.uniform_int(-q_max, q_max));
    for (auto& v : w)
      v = static_cast<int8_t>(overflowing ? -127 : rng.uniform_int(-127, 127));
    for (auto& v : scales)
      v = rng.uniform(1e-6f, 1e-3f);
    for (auto& v : bias)
      v = rng.uniform(-1, 1);
    const float x_scale = rng.uniform(1e-4f, 1e-2f);
    const bool relu = trial % 2 == 1;
    s16_dense_direct_reference(batch, in, out, x.data(), x_scale, w.data(), scales.data(),
                               bias.data(), relu, want.data());
    if (!overflowing) {
      for (int b = 0; b < batch; ++b)
        for (int o = 0; o < out; ++o) {
          int64_t sum = 0;
          for (int i = 0; i < in; ++i)
            sum += int64_t{x[static_cast<size_t>(b) * in + i]} * w[static_cast<size_t>(o) * in + i];
          float v = static_cast<float>(sum) * (x_scale * scales[o]) + bias[o];
          if (relu && !(v > 0)) v = 0;
          ASSERT_EQ(want[static_cast<size_t>(b) * out + o], v) << trial;
        }
    }
    std::vector<uint64_t> scratch(s16_dense_direct_scratch_bytes(in, out) / 8 + 1);
    for (KernelPath path : testing::paths_under_test()) {
      testing::PathScope scope(path, 1);
      std::vector<float> got(want.size());
      ASSERT_TRUE(s16_dense_direct(batch, in, out, x.data(), x_scale, w.data(), scales.data(),
                                   bias.data(), relu, got.data(), scratch.data(),
                                   scratch.size() * 8)
                      .ok());
      ASSERT_TRUE(testing::same_bits(got, want)) << kernel_path_name(path) << " trial " << trial;
    }
  }
}

TEST(S16Layers, BadArgumentsAreStatuses) {
  Conv2dShape s{1, 4, 4, 1, 2, 3, 3, 1, 0};
  int16_t in[16] = {};
  int8_t w[18] = {};
  float scales[2] = {1, 1}, out[8] = {};
  alignas(8) uint8_t scratch[256];
  EXPECT_EQ(s16_conv2d_direct_scratch_bytes(s), 96u);  // 4 channels x 12 (9 rounded up) x 2 B
  EXPECT_TRUE(s16_conv2d_direct(s, in, 1, w, scales, nullptr, false, out, scratch, 96).ok());
  EXPECT_FALSE(s16_conv2d_direct(s, in, 1, w, scales, nullptr, false, out, scratch, 95).ok());
  EXPECT_FALSE(s16_conv2d_direct(s, in, 1, w, scales, nullptr, false, out, scratch + 4, 128).ok());
  EXPECT_FALSE(s16_conv2d_direct(s, in, 1, w, nullptr, nullptr, false, out, scratch, 128).ok());
  s.pad = 1;
  EXPECT_EQ(s16_conv2d_direct(s, in, 1, w, scales, nullptr, false, out, scratch, 128).code(),
            StatusCode::kUnimplemented);
  EXPECT_EQ(s16_dense_direct_scratch_bytes(9, 3), 24u);
  EXPECT_FALSE(s16_dense_direct(1, 9, 2, in, 1, w, scales, nullptr, false, out, scratch, 23).ok());
  EXPECT_TRUE(s16_dense_direct(1, 9, 2, in, 1, w, scales, nullptr, false, out, scratch, 24).ok());
  EXPECT_FALSE(s16_dense_direct(0, 9, 2, in, 1, w, scales, nullptr, false, out, scratch, 24).ok());
  EXPECT_FALSE(s16_dense_direct(1, 9, 2, in, 1, w, nullptr, nullptr, false, out, scratch, 24).ok());
}

TEST(S16Widen, CopiesEveryByte) {
  uint8_t bytes[256];
  int16_t q[256];
  for (int i = 0; i < 256; ++i)
    bytes[i] = static_cast<uint8_t>(255 - i);
  s16_widen_u8(256, bytes, q);
  for (int i = 0; i < 256; ++i)
    ASSERT_EQ(q[i], 255 - i);
}

}  // namespace
}  // namespace rls::kernels
