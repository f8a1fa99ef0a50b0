// conv2d: the im2col + GEMM passes against the direct-loop references on random shapes (strides,
// padding, ragged channel counts) and on the three DQN layers; the backward passes against central
// finite differences of a double-precision forward pass; 1 and 2 workers bit-identical; errors.
//
// Tolerance. Each output of each pass is a sum of `terms` products (patch for the forward pass,
// at most kh*kw*out_c for backward data, batch*out_h*out_w for backward filter) plus a bias. Both
// the reference and the GEMM path are within gamma_n * S of the exact value (see gemm_test.cc;
// n = terms + 2 * k blocks + 6 roundings, col2im's additions included), with S the same sum taken
// over absolute values; so they are within 2 gamma_n S of each other. S is computed by running the
// reference on |inputs|, which is exact to within a relative 1e-5 (negligible in a bound).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "conv2d_test_util.h"
#include "kernel_test_util.h"
#include "kernels/conv2d.h"
#include "kernels/kernel_path.h"
#include "runtime/host/heap_guard.h"
#include "runtime/parallel.h"

namespace rls::kernels {
namespace {

using testing::absolute;
using testing::expect_within;
using testing::PathScope;
using testing::TestRng;

size_t input_size(const Conv2dShape& s) {
  return static_cast<size_t>(s.batch) * s.in_h * s.in_w * s.in_c;
}
size_t output_size(const Conv2dShape& s) {
  return static_cast<size_t>(s.batch) * s.out_h() * s.out_w() * s.out_c;
}
size_t weight_size(const Conv2dShape& s) {
  return static_cast<size_t>(s.out_c) * s.patch();
}

struct ConvData {
  std::vector<float> input, weights, bias, grad_output;
  ConvData(const Conv2dShape& s, TestRng& rng)
      : input(input_size(s)), weights(weight_size(s)), bias(s.out_c), grad_output(output_size(s)) {
    testing::fill_uniform(rng, input);
    testing::fill_uniform(rng, weights);
    testing::fill_uniform(rng, bias);
    testing::fill_uniform(rng, grad_output);
  }
};

struct ConvResults {
  std::vector<float> output, grad_input, grad_weights, grad_bias;
};

size_t scratch_for_all(const Conv2dShape& s) {
  size_t bytes = f32_conv2d_forward_scratch_bytes(s);
  bytes = std::max(bytes, f32_conv2d_backward_data_scratch_bytes(s));
  return std::max(bytes, f32_conv2d_backward_filter_scratch_bytes(s));
}

// The three passes on the active path and runner.
ConvResults run_passes(const Conv2dShape& s, const ConvData& d, bool relu) {
  ConvResults r;
  r.output.assign(output_size(s), testing::quiet_nan());
  r.grad_input.assign(input_size(s), testing::quiet_nan());
  r.grad_weights.assign(weight_size(s), testing::quiet_nan());
  r.grad_bias.assign(s.out_c, testing::quiet_nan());
  // NaN scratch: every pass must overwrite what it uses.
  const size_t bytes = scratch_for_all(s);
  std::vector<float> scratch(bytes / sizeof(float) + 2, testing::quiet_nan());
  unsigned char* base = reinterpret_cast<unsigned char*>(scratch.data()) + 4;
  Status st = f32_conv2d_forward(s, d.input.data(), d.weights.data(), d.bias.data(), relu,
                                 r.output.data(), base, bytes);
  EXPECT_TRUE(st.ok()) << st.message();
  st = f32_conv2d_backward_data(s, d.grad_output.data(), d.weights.data(), r.grad_input.data(),
                                base, bytes);
  EXPECT_TRUE(st.ok()) << st.message();
  st = f32_conv2d_backward_filter(s, d.input.data(), d.grad_output.data(), r.grad_weights.data(),
                                  r.grad_bias.data(), base, bytes);
  EXPECT_TRUE(st.ok()) << st.message();
  return r;
}

ConvResults run_dispatched(const Conv2dShape& s, const ConvData& d, bool relu, KernelPath path,
                           int workers) {
  PathScope scope(path, workers);
  return run_passes(s, d, relu);
}

ConvResults run_reference(const Conv2dShape& s, const std::vector<float>& input,
                          const std::vector<float>& weights, const std::vector<float>& bias,
                          const std::vector<float>& grad_output, bool relu) {
  ConvResults r;
  r.output.resize(output_size(s));
  r.grad_input.resize(input_size(s));
  r.grad_weights.resize(weight_size(s));
  r.grad_bias.resize(s.out_c);
  EXPECT_TRUE(
      f32_conv2d_forward_scalar(s, input.data(), weights.data(), bias.data(), relu, r.output.data())
          .ok());
  EXPECT_TRUE(
      f32_conv2d_backward_data_scalar(s, grad_output.data(), weights.data(), r.grad_input.data())
          .ok());
  EXPECT_TRUE(f32_conv2d_backward_filter_scalar(s, input.data(), grad_output.data(),
                                                r.grad_weights.data(), r.grad_bias.data())
                  .ok());
  return r;
}

std::string describe(const Conv2dShape& s) {
  char text[200];
  std::snprintf(text, sizeof text,
                "batch=%d in=%dx%dx%d out_c=%d kernel=%dx%d stride=%d pad=%d (out %dx%d)", s.batch,
                s.in_h, s.in_w, s.in_c, s.out_c, s.kernel_h, s.kernel_w, s.stride, s.pad, s.out_h(),
                s.out_w());
  return text;
}

void check_against_reference(const Conv2dShape& s, uint64_t seed, bool relu) {
  SCOPED_TRACE(describe(s));
  ASSERT_TRUE(conv2d_validate(s).ok());
  TestRng rng(seed);
  const ConvData d(s, rng);
  const ConvResults want = run_reference(s, d.input, d.weights, d.bias, d.grad_output, relu);
  // Magnitudes: the same sums over absolute values (no ReLU: it only shrinks errors).
  const ConvResults mag = run_reference(s, absolute(d.input), absolute(d.weights), absolute(d.bias),
                                        absolute(d.grad_output), false);
  for (KernelPath path : testing::paths_under_test()) {
    SCOPED_TRACE(kernel_path_name(path));
    const ConvResults one = run_dispatched(s, d, relu, path, 1);
    expect_within(one.output, want.output, mag.output, testing::conv_gamma_for(s.patch()),
                  "output");
    expect_within(one.grad_input, want.grad_input, mag.grad_input,
                  testing::conv_gamma_for(s.kernel_h * s.kernel_w * s.out_c), "grad_input");
    const int rows = s.batch * s.out_h() * s.out_w();
    expect_within(one.grad_weights, want.grad_weights, mag.grad_weights,
                  testing::conv_gamma_for(rows), "grad_weights");
    expect_within(one.grad_bias, want.grad_bias, mag.grad_bias, testing::conv_gamma_for(rows),
                  "grad_bias");
    const ConvResults two = run_dispatched(s, d, relu, path, 2);
    EXPECT_TRUE(testing::same_bits(one.output, two.output));
    EXPECT_TRUE(testing::same_bits(one.grad_input, two.grad_input));
    EXPECT_TRUE(testing::same_bits(one.grad_weights, two.grad_weights));
    EXPECT_TRUE(testing::same_bits(one.grad_bias, two.grad_bias));
  }
}

Conv2dShape make(int batch, int h, int w, int c, int out_c, int kh, int kw, int stride, int pad) {
  Conv2dShape s;
  s.batch = batch;
  s.in_h = h;
  s.in_w = w;
  s.in_c = c;
  s.out_c = out_c;
  s.kernel_h = kh;
  s.kernel_w = kw;
  s.stride = stride;
  s.pad = pad;
  return s;
}

// The Nature-DQN layers (docs/DESIGN.md; the paper's Table I).
Conv2dShape dqn_conv1(int batch) {
  return make(batch, 84, 84, 1, 32, 8, 8, 4, 0);
}
Conv2dShape dqn_conv2(int batch) {
  return make(batch, 20, 20, 32, 64, 4, 4, 2, 0);
}
Conv2dShape dqn_conv3(int batch) {
  return make(batch, 9, 9, 64, 64, 3, 3, 1, 0);
}

TEST(Conv2d, RandomShapesMatchDirectLoops) {
  TestRng rng(77);
  int cases = 0;
  while (cases < 80) {
    const int kh = rng.uniform_int(1, 5);
    const int kw = rng.uniform_int(1, 5);
    Conv2dShape s = make(rng.uniform_int(1, 3), rng.uniform_int(1, 14), rng.uniform_int(1, 14),
                         rng.uniform_int(1, 9), rng.uniform_int(1, 21), kh, kw,
                         rng.uniform_int(1, 4), rng.uniform_int(0, std::min(kh, kw) - 1));
    if (!conv2d_validate(s).ok()) continue;
    check_against_reference(s, 1000 + cases, (cases & 1) != 0);
    ++cases;
  }
}

TEST(Conv2d, DqnLayersMatchDirectLoops) {
  check_against_reference(dqn_conv1(3), 1, true);
  check_against_reference(dqn_conv2(3), 2, true);
  check_against_reference(dqn_conv3(3), 3, true);
}

TEST(Conv2d, DqnLayersAtTrainingBatchMatchDirectLoops) {
  check_against_reference(dqn_conv2(32), 4, true);
  check_against_reference(dqn_conv3(32), 5, true);
}

TEST(Conv2d, OneByOneConvolutionReadsInputInPlace) {
  const Conv2dShape s = make(2, 5, 7, 3, 4, 1, 1, 1, 0);
  check_against_reference(s, 6, false);
  check_against_reference(make(2, 5, 7, 3, 4, 1, 1, 2, 0), 7, false);
}

// A runner that calls its workers one after another, the last first: that worker empties its own
// share and then takes every other share from the back, and the others, worker 0 last, find
// nothing left. What a busy host does to a slowed worker, made certain.
class LastFirstRunner : public ParallelRunner {
 public:
  explicit LastFirstRunner(int workers) : workers_(workers) {}
  int worker_count() const override { return workers_; }
  void run(ParallelTask task, void* context) override {
    for (int w = workers_ - 1; w >= 0; --w)
      task(context, w, workers_);
  }

 private:
  int workers_;
};

// Units taken over from another worker's share give the bits of one worker.
TEST(Conv2d, UnitsTakenOverFromAnotherWorkerGiveTheSameBits) {
  const Conv2dShape shapes[] = {dqn_conv1(32), dqn_conv2(32), dqn_conv3(32),
                                make(3, 11, 9, 5, 7, 3, 2, 2, 1)};
  uint64_t seed = 40;
  for (const Conv2dShape& s : shapes) {
    SCOPED_TRACE(describe(s));
    TestRng rng(seed++);
    const ConvData d(s, rng);
    for (KernelPath path : testing::paths_under_test()) {
      SCOPED_TRACE(kernel_path_name(path));
      const ConvResults one = run_dispatched(s, d, true, path, 1);
      LastFirstRunner runner(3);
      kernels::PathScope scope(path, &runner);
      const ConvResults taken_over = run_passes(s, d, true);
      EXPECT_TRUE(testing::same_bits(one.output, taken_over.output));
      EXPECT_TRUE(testing::same_bits(one.grad_input, taken_over.grad_input));
      EXPECT_TRUE(testing::same_bits(one.grad_weights, taken_over.grad_weights));
      EXPECT_TRUE(testing::same_bits(one.grad_bias, taken_over.grad_bias));
    }
  }
}

// A scratch sized for one worker must still work (on fewer workers) when a pool is set, give the
// same bits, and no pass may allocate.
TEST(Conv2d, OneWorkerScratchUnderAPoolAndNoAllocation) {
  const Conv2dShape s = dqn_conv2(4);
  TestRng rng(31);
  const ConvData d(s, rng);
  const ConvResults one = run_dispatched(s, d, true, default_kernel_path(), 1);
  size_t bytes = 0;
  {
    PathScope scope(default_kernel_path(), 1);
    bytes = scratch_for_all(s);
  }
  PathScope scope(default_kernel_path(), 2);
  std::vector<unsigned char> scratch(bytes);
  ConvResults two = one;
  // Wait until the new pool's workers have run once: a starting thread may allocate (ASan's
  // per-thread set-up does), racing with the count; what must not allocate are the calls.
  parallel_run(
      parallel_runner(), [](void*, int, int) {}, nullptr);
  const uint64_t before = heap_guard::allocation_count();
  ASSERT_TRUE(f32_conv2d_forward(s, d.input.data(), d.weights.data(), d.bias.data(), true,
                                 two.output.data(), scratch.data(), bytes)
                  .ok());
  ASSERT_TRUE(f32_conv2d_backward_data(s, d.grad_output.data(), d.weights.data(),
                                       two.grad_input.data(), scratch.data(), bytes)
                  .ok());
  ASSERT_TRUE(f32_conv2d_backward_filter(s, d.input.data(), d.grad_output.data(),
                                         two.grad_weights.data(), two.grad_bias.data(),
                                         scratch.data(), bytes)
                  .ok());
  EXPECT_EQ(heap_guard::allocation_count(), before);
  EXPECT_TRUE(testing::same_bits(one.output, two.output));
  EXPECT_TRUE(testing::same_bits(one.grad_input, two.grad_input));
  EXPECT_TRUE(testing::same_bits(one.grad_weights, two.grad_weights));
  EXPECT_TRUE(testing::same_bits(one.grad_bias, two.grad_bias));
}

// --- uint8 planes ---------------------------------------------------------------------------

// The forward and backward filter passes on uint8 planes against the f32 passes on the planes
// converted here (float(byte) / 255 as float(byte) * (1 / 255), the network's input), on every
// path and on 1 and 2 workers: the same floats reach the same GEMMs in the same order, so the
// same bits. conv1 at the training batch, on a 4-frame stack, a padded ragged shape and a 1x1
// convolution (read in place by the f32 passes, through im2col by the u8 ones).
TEST(Conv2dU8, ForwardAndFilterGradientGiveTheBitsOfTheConvertedInput) {
  const Conv2dShape shapes[] = {dqn_conv1(32), make(3, 84, 84, 4, 32, 8, 8, 4, 0),
                                make(2, 11, 9, 3, 5, 3, 2, 2, 1), make(2, 5, 7, 3, 4, 1, 1, 1, 0)};
  const float scale = 1.0f / 255.0f;
  uint64_t seed = 70;
  for (const Conv2dShape& s : shapes) {
    SCOPED_TRACE(describe(s));
    TestRng rng(seed++);
    const size_t pixels = static_cast<size_t>(s.in_h) * s.in_w;
    std::vector<std::vector<uint8_t>> bytes(static_cast<size_t>(s.batch) * s.in_c,
                                            std::vector<uint8_t>(pixels));
    std::vector<const uint8_t*> planes;
    for (auto& plane : bytes) {
      for (uint8_t& byte : plane)
        byte = static_cast<uint8_t>(rng.uniform_int(0, 255));
      planes.push_back(plane.data());
    }
    ConvData d(s, rng);
    for (int b = 0; b < s.batch; ++b) {
      for (size_t p = 0; p < pixels; ++p) {
        for (int c = 0; c < s.in_c; ++c) {
          d.input[(static_cast<size_t>(b) * pixels + p) * s.in_c + c] =
              static_cast<float>(bytes[static_cast<size_t>(b) * s.in_c + c][p]) * scale;
        }
      }
    }
    const U8Planes input{planes.data(), scale};
    for (KernelPath path : testing::paths_under_test()) {
      for (int workers : {1, 2}) {
        SCOPED_TRACE(::testing::Message()
                     << kernel_path_name(path) << ", " << workers << " workers");
        PathScope scope(path, workers);
        const ConvResults want = run_passes(s, d, true);
        size_t bytes_needed = f32_conv2d_forward_u8_scratch_bytes(s);
        bytes_needed = std::max(bytes_needed, f32_conv2d_backward_filter_u8_scratch_bytes(s));
        std::vector<float> scratch(bytes_needed / sizeof(float) + 2, testing::quiet_nan());
        unsigned char* base = reinterpret_cast<unsigned char*>(scratch.data()) + 4;
        std::vector<float> output(output_size(s), testing::quiet_nan());
        std::vector<float> grad_weights(weight_size(s), testing::quiet_nan());
        std::vector<float> grad_bias(s.out_c, testing::quiet_nan());
        Status st = f32_conv2d_forward_u8(s, input, d.weights.data(), d.bias.data(), true,
                                          output.data(), base, bytes_needed);
        ASSERT_TRUE(st.ok()) << st.message();
        st = f32_conv2d_backward_filter_u8(s, input, d.grad_output.data(), grad_weights.data(),
                                           grad_bias.data(), base, bytes_needed);
        ASSERT_TRUE(st.ok()) << st.message();
        EXPECT_TRUE(testing::same_bits(output, want.output));
        EXPECT_TRUE(testing::same_bits(grad_weights, want.grad_weights));
        EXPECT_TRUE(testing::same_bits(grad_bias, want.grad_bias));
      }
    }
  }
}

TEST(Conv2dU8, NullPlanesAndShortScratch) {
  const Conv2dShape s = make(2, 6, 6, 2, 3, 3, 3, 1, 0);
  std::vector<uint8_t> plane(36, 7);
  std::vector<const uint8_t*> planes(4, plane.data());
  std::vector<float> w(weight_size(s)), y(output_size(s)), g(output_size(s)), gw(weight_size(s));
  const size_t bytes = f32_conv2d_forward_u8_scratch_bytes(s);
  std::vector<unsigned char> scratch(bytes);
  Status st = f32_conv2d_forward_u8(s, U8Planes{nullptr, 1.0f}, w.data(), nullptr, false, y.data(),
                                    scratch.data(), bytes);
  EXPECT_NE(std::strstr(st.message(), "input=null"), nullptr) << st.message();
  planes[3] = nullptr;
  st = f32_conv2d_forward_u8(s, U8Planes{planes.data(), 1.0f}, w.data(), nullptr, false, y.data(),
                             scratch.data(), bytes);
  EXPECT_NE(std::strstr(st.message(), "input plane 3 of 4 is null"), nullptr) << st.message();
  st = f32_conv2d_backward_filter_u8(s, U8Planes{planes.data(), 1.0f}, g.data(), gw.data(), nullptr,
                                     scratch.data(), bytes);
  EXPECT_NE(std::strstr(st.message(), "input plane 3 of 4 is null"), nullptr) << st.message();
  planes[3] = plane.data();
  st = f32_conv2d_backward_filter_u8(s, U8Planes{planes.data(), 1.0f}, g.data(), gw.data(), nullptr,
                                     scratch.data(), 10);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(st.message(), "scratch has 10 B, need "), nullptr) << st.message();
}

// --- Finite differences ---------------------------------------------------------------------

// L(x, w, b) = sum_o g_o * (conv(x, w) + b)_o in double precision. L is linear in each of x, w and
// b, so a central difference with any step is exact up to double rounding: what it checks is that
// the backward passes are the true adjoints of the forward pass.
double loss_double(const Conv2dShape& s, const std::vector<double>& x, const std::vector<double>& w,
                   const std::vector<double>& b, const std::vector<float>& g) {
  double loss = 0.0;
  for (int n = 0; n < s.batch; ++n)
    for (int oy = 0; oy < s.out_h(); ++oy)
      for (int ox = 0; ox < s.out_w(); ++ox)
        for (int oc = 0; oc < s.out_c; ++oc) {
          double acc = b[oc];
          for (int ky = 0; ky < s.kernel_h; ++ky) {
            const int iy = oy * s.stride - s.pad + ky;
            if (iy < 0 || iy >= s.in_h) continue;
            for (int kx = 0; kx < s.kernel_w; ++kx) {
              const int ix = ox * s.stride - s.pad + kx;
              if (ix < 0 || ix >= s.in_w) continue;
              for (int ic = 0; ic < s.in_c; ++ic) {
                acc += w[((static_cast<size_t>(oc) * s.kernel_h + ky) * s.kernel_w + kx) * s.in_c +
                         ic] *
                       x[((static_cast<size_t>(n) * s.in_h + iy) * s.in_w + ix) * s.in_c + ic];
              }
            }
          }
          loss +=
              acc * g[((static_cast<size_t>(n) * s.out_h() + oy) * s.out_w() + ox) * s.out_c + oc];
        }
  return loss;
}

std::vector<double> to_double(const std::vector<float>& v) {
  return std::vector<double>(v.begin(), v.end());
}

// Compares `got[i]` with the central difference of L in the tensor `which` (0 input, 1 weights,
// 2 bias) at `samples` random indices (all of them when the tensor is small).
void expect_matches_finite_differences(const Conv2dShape& s, const ConvData& d, int which,
                                       const std::vector<float>& got,
                                       const std::vector<float>& magnitude, double gamma,
                                       TestRng& rng, int samples) {
  std::vector<double> x = to_double(d.input), w = to_double(d.weights), b = to_double(d.bias);
  std::vector<double>& t = which == 0 ? x : which == 1 ? w : b;
  const char* names[] = {"d input", "d weights", "d bias"};
  const int count = static_cast<int>(t.size());
  const int n = std::min(count, samples);
  const double h = 0.5;
  for (int q = 0; q < n; ++q) {
    const int i = n == count ? q : rng.uniform_int(0, count - 1);
    const double saved = t[i];
    t[i] = saved + h;
    const double up = loss_double(s, x, w, b, d.grad_output);
    t[i] = saved - h;
    const double down = loss_double(s, x, w, b, d.grad_output);
    t[i] = saved;
    const double fd = (up - down) / (2 * h);
    // gamma * S bounds the float kernel's error; 1e-12 covers the double rounding of L.
    const double bound = gamma * magnitude[i] * 1.01 + 1e-12 * (1.0 + std::fabs(up));
    EXPECT_NEAR(got[i], fd, bound) << names[which] << "[" << i << "]";
  }
}

void check_finite_differences(const Conv2dShape& s, uint64_t seed) {
  SCOPED_TRACE(describe(s));
  TestRng rng(seed);
  const ConvData d(s, rng);
  const ConvResults mag = run_reference(s, absolute(d.input), absolute(d.weights), absolute(d.bias),
                                        absolute(d.grad_output), false);
  const int rows = s.batch * s.out_h() * s.out_w();
  for (KernelPath path : testing::paths_under_test()) {
    SCOPED_TRACE(kernel_path_name(path));
    const ConvResults r = run_dispatched(s, d, false, path, 1);
    expect_matches_finite_differences(s, d, 0, r.grad_input, mag.grad_input,
                                      testing::conv_gamma_for(s.kernel_h * s.kernel_w * s.out_c),
                                      rng, 40);
    expect_matches_finite_differences(s, d, 1, r.grad_weights, mag.grad_weights,
                                      testing::conv_gamma_for(rows), rng, 40);
    expect_matches_finite_differences(s, d, 2, r.grad_bias, mag.grad_bias,
                                      testing::conv_gamma_for(rows), rng, 40);
  }
}

TEST(Conv2dGradients, MatchFiniteDifferencesOnSmallShapes) {
  check_finite_differences(make(2, 7, 6, 3, 5, 3, 3, 1, 1), 11);
  check_finite_differences(make(1, 9, 9, 2, 4, 4, 4, 2, 0), 12);
  check_finite_differences(make(2, 8, 11, 1, 3, 5, 2, 3, 1), 13);
  check_finite_differences(make(3, 4, 4, 4, 2, 1, 1, 1, 0), 14);
}

TEST(Conv2dGradients, MatchFiniteDifferencesOnDqnLayers) {
  check_finite_differences(dqn_conv1(1), 21);
  check_finite_differences(dqn_conv2(1), 22);
  check_finite_differences(dqn_conv3(2), 23);
}

// --- Bad arguments --------------------------------------------------------------------------

void expect_invalid(const Conv2dShape& s, const char* text) {
  const Status status = conv2d_validate(s);
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument) << describe(s);
  EXPECT_NE(std::strstr(status.message(), text), nullptr) << status.message();
  EXPECT_EQ(f32_conv2d_forward_scratch_bytes(s), 0u);
  float buffer[16] = {};
  const Status forward =
      f32_conv2d_forward(s, buffer, buffer, nullptr, false, buffer + 8, buffer, sizeof buffer);
  EXPECT_EQ(forward.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(f32_conv2d_backward_data_scalar(s, buffer, buffer, buffer + 8).code(),
            StatusCode::kInvalidArgument);
}

TEST(Conv2dBadArgs, ShapeErrors) {
  expect_invalid(make(0, 8, 8, 1, 1, 3, 3, 1, 0), "sizes must be positive");
  expect_invalid(make(1, 8, -8, 1, 1, 3, 3, 1, 0), "sizes must be positive");
  expect_invalid(make(1, 8, 8, 1, 0, 3, 3, 1, 0), "sizes must be positive");
  expect_invalid(make(1, 8, 8, 1, 1, 3, 0, 1, 0), "sizes must be positive");
  expect_invalid(make(1, 8, 8, 1, 1, 3, 3, 0, 0), "pad not negative (stride=0 pad=0)");
  expect_invalid(make(1, 8, 8, 1, 1, 3, 3, 1, -1), "pad not negative (stride=1 pad=-1)");
  expect_invalid(make(1, 2, 8, 1, 1, 5, 3, 1, 1), "kernel 5x3 larger than padded input 4x10");
  expect_invalid(make(1, 8, 8, 1, 1, 3, 3, 1, 3), "pad=3 must be smaller than the kernel 3x3");
  expect_invalid(make(70000, 300, 300, 1, 1, 1, 1, 1, 0), "shape too large");
}

TEST(Conv2dBadArgs, NullPointersAndScratch) {
  const Conv2dShape s = make(1, 6, 6, 2, 3, 3, 3, 1, 0);
  std::vector<float> x(input_size(s)), w(weight_size(s)), y(output_size(s)), g(output_size(s));
  std::vector<float> gx(input_size(s)), gw(weight_size(s));
  const size_t bytes = scratch_for_all(s);
  std::vector<unsigned char> scratch(bytes);
  Status st =
      f32_conv2d_forward(s, nullptr, w.data(), nullptr, false, y.data(), scratch.data(), bytes);
  EXPECT_NE(std::strstr(st.message(), "input=null"), nullptr) << st.message();
  st = f32_conv2d_backward_data(s, g.data(), nullptr, gx.data(), scratch.data(), bytes);
  EXPECT_NE(std::strstr(st.message(), "weights=null"), nullptr) << st.message();
  st = f32_conv2d_backward_filter(s, x.data(), g.data(), nullptr, nullptr, scratch.data(), bytes);
  EXPECT_NE(std::strstr(st.message(), "grad_weights=null"), nullptr) << st.message();
  EXPECT_EQ(f32_conv2d_forward_scalar(s, x.data(), w.data(), nullptr, false, nullptr).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(f32_conv2d_backward_filter_scalar(s, x.data(), nullptr, gw.data(), nullptr).code(),
            StatusCode::kInvalidArgument);

  st = f32_conv2d_forward(s, x.data(), w.data(), nullptr, false, y.data(), nullptr, bytes);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(std::strstr(st.message(), "conv2d forward: scratch is null, need "), nullptr)
      << st.message();
  const size_t need = f32_conv2d_backward_data_scratch_bytes(s);
  st = f32_conv2d_backward_data(s, g.data(), w.data(), gx.data(), scratch.data(), need - 1);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(st.message(), "conv2d backward data: scratch has "), nullptr)
      << st.message();
  st = f32_conv2d_backward_filter(s, x.data(), g.data(), gw.data(), nullptr, scratch.data(), 10);
  EXPECT_EQ(st.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(st.message(), "scratch has 10 B, need "), nullptr) << st.message();
}

}  // namespace
}  // namespace rls::kernels
