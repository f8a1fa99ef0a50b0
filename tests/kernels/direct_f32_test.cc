// The f32 direct layers (kernels/direct.h) on every kernel path this CPU can run, against a
// double-precision loop and against the scalar path: the DQN's shapes and ragged ones (runs that
// end in a partial vector, channel counts that leave tiles short, strides 1..4), u8 and f32
// inputs, with and without bias and ReLU. The bound is direct_f32_internal.h's: every path is
// within (K + 8) * u * (s * sum|w * x| + |bias|) of the exact value, two paths within twice that.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "kernels/conv2d.h"
#include "kernels/direct.h"
#include "tests/kernels/kernel_test_util.h"

namespace rls::kernels {
namespace {

using testing::PathScope;
using testing::TestRng;

// A value past the end of every output: a kernel that writes beyond its output changes it.
constexpr float kGuard = 12345.0f;
constexpr size_t kGuardCount = 16;

struct Want {
  std::vector<double> value;  // exact to double rounding, after bias and ReLU
  std::vector<double> bound;  // (K + 8) * u * (s * sum|w * x| + |bias|)
};

double finish(double sum, double bias, bool relu) {
  const double v = sum + bias;
  return relu && !(v > 0) ? 0.0 : v;
}

// x(i) is the real value of input element i (byte * scale for u8 inputs).
template <typename X>
Want conv_reference(const Conv2dShape& s, X x, const std::vector<float>& w, const float* bias,
                    bool relu) {
  Want want;
  const double u = testing::kUnitRoundoff;
  for (int b = 0; b < s.batch; ++b)
    for (int oy = 0; oy < s.out_h(); ++oy)
      for (int ox = 0; ox < s.out_w(); ++ox)
        for (int oc = 0; oc < s.out_c; ++oc) {
          double sum = 0, mag = 0;
          for (int ky = 0; ky < s.kernel_h; ++ky)
            for (int kx = 0; kx < s.kernel_w; ++kx)
              for (int ic = 0; ic < s.in_c; ++ic) {
                const size_t i = ((static_cast<size_t>(b) * s.in_h + oy * s.stride + ky) * s.in_w +
                                  ox * s.stride + kx) *
                                     s.in_c +
                                 ic;
                const double p =
                    double{
                        w[((static_cast<size_t>(oc) * s.kernel_h + ky) * s.kernel_w + kx) * s.in_c +
                          ic]} *
                    x(i);
                sum += p;
                mag += std::fabs(p);
              }
          const double bv = bias != nullptr ? bias[oc] : 0.0;
          want.value.push_back(finish(sum, bv, relu));
          want.bound.push_back((s.patch() + 8) * u * (mag + std::fabs(bv)) * 1.001 + 1e-30);
        }
  return want;
}

void expect_within(const std::vector<float>& got, const Want& want, const std::vector<float>& ref,
                   const char* what) {
  ASSERT_EQ(got.size(), want.value.size() + kGuardCount);
  for (size_t i = 0; i < want.value.size(); ++i) {
    ASSERT_LE(std::fabs(got[i] - want.value[i]), want.bound[i])
        << what << " output " << i << ": " << got[i] << " vs " << want.value[i];
    ASSERT_LE(std::fabs(got[i] - ref[i]), 2 * want.bound[i])
        << what << " output " << i << ": " << got[i] << " vs scalar " << ref[i];
  }
  for (size_t i = want.value.size(); i < got.size(); ++i)
    ASSERT_EQ(got[i], kGuard) << what << ": wrote past the output";
}

std::vector<float> guarded(size_t n) {
  std::vector<float> v(n + kGuardCount, testing::quiet_nan());
  for (size_t i = n; i < v.size(); ++i)
    v[i] = kGuard;
  return v;
}

Conv2dShape ragged_conv(TestRng& rng) {
  Conv2dShape s{};
  s.batch = rng.uniform_int(1, 2);
  s.kernel_h = rng.uniform_int(1, 8);
  s.kernel_w = rng.uniform_int(1, 8);
  s.stride = rng.uniform_int(1, 4);
  s.in_h = s.kernel_h + rng.uniform_int(0, 9);
  s.in_w = s.kernel_w + rng.uniform_int(0, 9);
  s.in_c = rng.uniform_int(1, 9);
  s.out_c = rng.uniform_int(1, 70);
  s.pad = 0;
  return s;
}

// Both convolutions of one shape on every path: f32 input and u8 input (scale 1/255).
void check_conv(const Conv2dShape& s, TestRng& rng, bool with_bias, bool relu, int trial) {
  const size_t in_count = static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c;
  std::vector<float> in(in_count), w(static_cast<size_t>(s.out_c) * s.patch()), bias(s.out_c);
  std::vector<uint8_t> in_u8(in_count);
  testing::fill_uniform(rng, in);
  testing::fill_uniform(rng, w);
  testing::fill_uniform(rng, bias);
  for (auto& v : in_u8)
    v = static_cast<uint8_t>(rng.uniform_int(0, 255));
  const float scale = 1.0f / 255.0f;
  const float* b = with_bias ? bias.data() : nullptr;
  const Want want = conv_reference(
      s, [&](size_t i) { return double{in[i]}; }, w, b, relu);
  const Want want_u8 = conv_reference(
      s, [&](size_t i) { return double{scale} * in_u8[i]; }, w, b, relu);
  const size_t out_count = want.value.size();
  std::vector<float> ref = guarded(out_count), ref_u8 = guarded(out_count);
  {
    PathScope scope(KernelPath::kScalar, 1);
    ASSERT_TRUE(f32_conv2d_direct(s, in.data(), w.data(), b, relu, ref.data()).ok());
    ASSERT_TRUE(
        f32_conv2d_direct_u8(s, in_u8.data(), scale, w.data(), b, relu, ref_u8.data()).ok());
  }
  for (KernelPath path : testing::paths_under_test()) {
    PathScope scope(path, 1);
    SCOPED_TRACE(::testing::Message()
                 << kernel_path_name(path) << " trial " << trial << ": batch " << s.batch << ", "
                 << s.in_h << "x" << s.in_w << "x" << s.in_c << " -> " << s.out_c << ", kernel "
                 << s.kernel_h << "x" << s.kernel_w << " stride " << s.stride << ", bias "
                 << with_bias << ", relu " << relu);
    std::vector<float> got = guarded(out_count), got_u8 = guarded(out_count);
    ASSERT_TRUE(f32_conv2d_direct(s, in.data(), w.data(), b, relu, got.data()).ok());
    ASSERT_TRUE(
        f32_conv2d_direct_u8(s, in_u8.data(), scale, w.data(), b, relu, got_u8.data()).ok());
    expect_within(got, want, ref, "f32");
    expect_within(got_u8, want_u8, ref_u8, "u8");
  }
}

TEST(DirectF32, DqnConvolutionsOnEveryPath) {
  TestRng rng(31);
  const Conv2dShape shapes[3] = {{1, 84, 84, 1, 32, 8, 8, 4, 0},
                                 {1, 20, 20, 32, 64, 4, 4, 2, 0},
                                 {1, 9, 9, 64, 64, 3, 3, 1, 0}};
  for (int i = 0; i < 3; ++i)
    check_conv(shapes[i], rng, /*with_bias=*/true, /*relu=*/true, i);
}

TEST(DirectF32, RaggedConvolutionsOnEveryPath) {
  TestRng rng(37);
  for (int trial = 0; trial < 160; ++trial) {
    const Conv2dShape s = ragged_conv(rng);
    ASSERT_TRUE(conv2d_validate(s).ok());
    check_conv(s, rng, trial % 4 < 2, trial % 2 == 1, trial);
  }
}

void check_dense(int batch, int in, int out, TestRng& rng, bool with_bias, bool relu) {
  std::vector<float> x(static_cast<size_t>(batch) * in), w(static_cast<size_t>(out) * in),
      bias(out);
  testing::fill_uniform(rng, x);
  testing::fill_uniform(rng, w);
  testing::fill_uniform(rng, bias);
  const float* b = with_bias ? bias.data() : nullptr;
  Want want;
  for (int r = 0; r < batch; ++r)
    for (int o = 0; o < out; ++o) {
      double sum = 0, mag = 0;
      for (int i = 0; i < in; ++i) {
        const double p =
            double{w[static_cast<size_t>(o) * in + i]} * x[static_cast<size_t>(r) * in + i];
        sum += p;
        mag += std::fabs(p);
      }
      const double bv = with_bias ? bias[o] : 0.0;
      want.value.push_back(finish(sum, bv, relu));
      want.bound.push_back((in + 8) * testing::kUnitRoundoff * (mag + std::fabs(bv)) * 1.001 +
                           1e-30);
    }
  const size_t out_count = want.value.size();
  std::vector<float> ref = guarded(out_count);
  {
    PathScope scope(KernelPath::kScalar, 1);
    ASSERT_TRUE(f32_dense_direct(batch, in, out, x.data(), w.data(), b, relu, ref.data()).ok());
  }
  for (KernelPath path : testing::paths_under_test()) {
    PathScope scope(path, 1);
    SCOPED_TRACE(::testing::Message()
                 << kernel_path_name(path) << ": batch " << batch << ", in " << in << ", out "
                 << out << ", bias " << with_bias << ", relu " << relu);
    std::vector<float> got = guarded(out_count);
    ASSERT_TRUE(f32_dense_direct(batch, in, out, x.data(), w.data(), b, relu, got.data()).ok());
    expect_within(got, want, ref, "dense");
  }
}

TEST(DirectF32, DqnDenseLayersOnEveryPath) {
  TestRng rng(41);
  check_dense(1, 3136, 512, rng, /*with_bias=*/true, /*relu=*/true);
  check_dense(1, 512, 4, rng, /*with_bias=*/true, /*relu=*/false);
  check_dense(1, 512, 18, rng, /*with_bias=*/false, /*relu=*/false);
}

TEST(DirectF32, RaggedDenseLayersOnEveryPath) {
  TestRng rng(43);
  for (int in = 1; in <= 70; in += 3)
    for (int out = 1; out <= 70; out += 5)
      check_dense(rng.uniform_int(1, 3), in, out, rng, (in + out) % 2 == 0, in % 3 == 1);
}

// The epilogue's ReLU is the scalar path's `!(v > 0) -> 0` on every path: -0 and NaN give +0.
TEST(DirectF32, ReluOfNegativeZeroAndNanIsPositiveZero) {
  const float nan = testing::quiet_nan();
  const float x[2] = {1.0f, 1.0f};
  const float w[6] = {-0.0f, -0.0f, nan, 1.0f, -1.0f, -2.0f};
  for (KernelPath path : testing::paths_under_test()) {
    PathScope scope(path, 1);
    float y[3] = {1, 1, 1};
    ASSERT_TRUE(f32_dense_direct(1, 2, 3, x, w, nullptr, true, y).ok());
    for (int o = 0; o < 3; ++o) {
      EXPECT_EQ(y[o], 0.0f) << kernel_path_name(path) << " row " << o;
      EXPECT_FALSE(std::signbit(y[o])) << kernel_path_name(path) << " row " << o;
    }
  }
}

}  // namespace
}  // namespace rls::kernels
