// The small kernels: exact expected values on hand-made inputs (they are single float operations,
// so equality is the right check), plus every argument error.
#include "kernels/elementwise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "kernel_test_util.h"
#include "kernels/elementwise_internal.h"

namespace rls::kernels {
namespace {

void expect_message(const Status& status, StatusCode code, const char* text) {
  EXPECT_EQ(status.code(), code) << status.message();
  EXPECT_NE(std::strstr(status.message(), text), nullptr) << status.message();
}

TEST(FromU8, ScalesEveryByte) {
  std::vector<uint8_t> in(300);
  for (size_t i = 0; i < in.size(); ++i)
    in[i] = static_cast<uint8_t>(i * 7);
  std::vector<float> out(in.size());
  ASSERT_TRUE(f32_from_u8(in.size(), in.data(), 1.0f / 255.0f, out.data()).ok());
  for (size_t i = 0; i < in.size(); ++i)
    EXPECT_EQ(out[i], static_cast<float>(in[i]) * (1.0f / 255.0f));
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_TRUE(f32_from_u8(0, nullptr, 1.0f, nullptr).ok());
  expect_message(f32_from_u8(3, nullptr, 1.0f, out.data()), StatusCode::kInvalidArgument,
                 "in is null");
  expect_message(f32_from_u8(3, in.data(), 1.0f, nullptr), StatusCode::kInvalidArgument,
                 "out is null");
}

TEST(BiasRelu, AddsBiasPerColumnThenClamps) {
  float data[] = {1, -2, 3, -4, 5, -6};
  const float bias[] = {0.5f, 1, -10};
  ASSERT_TRUE(f32_bias_relu(2, 3, bias, true, data).ok());
  const float want[] = {1.5f, 0, 0, 0, 6, 0};
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(data[i], want[i]) << i;
  float plain[] = {-1, 2};
  ASSERT_TRUE(f32_bias_relu(1, 2, nullptr, false, plain).ok());
  EXPECT_EQ(plain[0], -1);
  ASSERT_TRUE(f32_bias_relu(2, 1, nullptr, true, plain).ok());
  EXPECT_EQ(plain[0], 0);
  EXPECT_EQ(plain[1], 2);
  expect_message(f32_bias_relu(0, 3, bias, true, data), StatusCode::kInvalidArgument,
                 "rows=0 cols=3");
  expect_message(f32_bias_relu(2, 3, bias, true, nullptr), StatusCode::kInvalidArgument,
                 "data is null");
}

TEST(ReluBackward, PassesGradientWhereOutputPositive) {
  const float out[] = {0, 1, -1, 2, testing::quiet_nan()};
  float grad[] = {5, 6, 7, 8, 9};
  ASSERT_TRUE(f32_relu_backward(5, out, grad).ok());
  const float want[] = {0, 6, 0, 8, 0};
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(grad[i], want[i]) << i;
  EXPECT_TRUE(f32_relu_backward(0, nullptr, nullptr).ok());
  expect_message(f32_relu_backward(5, nullptr, grad), StatusCode::kInvalidArgument,
                 "output is null");
  expect_message(f32_relu_backward(5, out, nullptr), StatusCode::kInvalidArgument, "grad is null");
}

TEST(ColumnSum, SumsEachColumnOverRows) {
  const float grad[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  float sums[] = {99, 99, 99};
  ASSERT_TRUE(f32_column_sum(4, 3, grad, sums).ok());
  EXPECT_EQ(sums[0], 22);
  EXPECT_EQ(sums[1], 26);
  EXPECT_EQ(sums[2], 30);
  expect_message(f32_column_sum(4, -1, grad, sums), StatusCode::kInvalidArgument, "rows=4 cols=-1");
  expect_message(f32_column_sum(4, 3, nullptr, sums), StatusCode::kInvalidArgument, "grad is null");
  expect_message(f32_column_sum(4, 3, grad, nullptr), StatusCode::kInvalidArgument,
                 "grad_bias is null");
}

TEST(RowMaxArgmax, FirstMaximumWins) {
  const float q[] = {1, 3, 3, 2, -5, -4, -4, -6, 0, 0, 0, 0};
  float max[3];
  int32_t arg[3];
  ASSERT_TRUE(f32_row_max_argmax(3, 4, q, max, arg).ok());
  EXPECT_EQ(max[0], 3);
  EXPECT_EQ(arg[0], 1);
  EXPECT_EQ(max[1], -4);
  EXPECT_EQ(arg[1], 1);
  EXPECT_EQ(max[2], 0);
  EXPECT_EQ(arg[2], 0);
  ASSERT_TRUE(f32_row_max_argmax(3, 4, q, max, nullptr).ok());
  expect_message(f32_row_max_argmax(3, 0, q, max, arg), StatusCode::kInvalidArgument,
                 "rows=3 cols=0");
  expect_message(f32_row_max_argmax(3, 4, nullptr, max, arg), StatusCode::kInvalidArgument,
                 "data is null");
  expect_message(f32_row_max_argmax(3, 4, q, nullptr, arg), StatusCode::kInvalidArgument,
                 "max_out is null");
}

TEST(HuberTd, LossGradientAndSums) {
  // d = q[b][a_b] - y_b = 0.5, -2, 1 (the boundary is quadratic), -0.25.
  const float q[] = {0, 1.5f, 0, 0, /**/ -1, 0, 0, 0, /**/ 0, 0, 0, 3, /**/ 0, 0, 0.75f, 0};
  const int32_t action[] = {1, 0, 3, 2};
  const float target[] = {1, 1, 2, 1};
  std::vector<float> grad(16, 99.0f);
  float loss = 0, half = 0;
  ASSERT_TRUE(f32_huber_td(4, 4, q, action, target, 1.0f, grad.data(), &loss, &half).ok());
  // Losses: 0.125, 1 * (2 - 0.5) = 1.5, 0.5, 0.03125.
  EXPECT_FLOAT_EQ(loss, 0.125f + 1.5f + 0.5f + 0.03125f);
  EXPECT_FLOAT_EQ(half, 0.125f + 2.0f + 0.5f + 0.03125f);
  const float want[] = {0, 0.5f, 0, 0, -1, 0, 0, 0, 0, 0, 0, 1, 0, 0, -0.25f, 0};
  for (int i = 0; i < 16; ++i)
    EXPECT_EQ(grad[i], want[i]) << i;
  // Other deltas scale the linear part.
  ASSERT_TRUE(f32_huber_td(4, 4, q, action, target, 0.5f, grad.data(), &loss, nullptr).ok());
  EXPECT_FLOAT_EQ(loss, 0.125f + 0.5f * (2 - 0.25f) + 0.5f * (1 - 0.25f) + 0.03125f);
  EXPECT_EQ(grad[4], -0.5f);
  // Every output optional.
  EXPECT_TRUE(f32_huber_td(4, 4, q, action, target, 1.0f, nullptr, nullptr, nullptr).ok());
}

TEST(HuberTd, Errors) {
  const float q[] = {0, 0};
  const float target[] = {0};
  const int32_t bad_action[] = {2};
  const int32_t action[] = {1};
  float loss;
  expect_message(f32_huber_td(0, 2, q, action, target, 1.0f, nullptr, &loss, nullptr),
                 StatusCode::kInvalidArgument, "batch=0 actions=2");
  expect_message(f32_huber_td(1, 2, nullptr, action, target, 1.0f, nullptr, &loss, nullptr),
                 StatusCode::kInvalidArgument, "q is null");
  expect_message(f32_huber_td(1, 2, q, nullptr, target, 1.0f, nullptr, &loss, nullptr),
                 StatusCode::kInvalidArgument, "action is null");
  expect_message(f32_huber_td(1, 2, q, action, nullptr, 1.0f, nullptr, &loss, nullptr),
                 StatusCode::kInvalidArgument, "target is null");
  expect_message(f32_huber_td(1, 2, q, action, target, 0.0f, nullptr, &loss, nullptr),
                 StatusCode::kInvalidArgument, "delta=0 must be positive");
  expect_message(f32_huber_td(1, 2, q, bad_action, target, 1.0f, nullptr, &loss, nullptr),
                 StatusCode::kOutOfRange, "action[0]=2 outside [0, 2)");
}

}  // namespace
}  // namespace rls::kernels

namespace rls::kernels {
namespace {

using testing::PathScope;
using testing::TestRng;

// Counts around the 16-lane vectors and the worker split, plus the DQN's parameter count.
const size_t kCounts[] = {1, 7, 15, 16, 17, 31, 33, 255, 65536 + 5, 1680036};

// The update by its definition, in double: each float operation of the kernel rounds once, so
// the kernel is within a few units in the last place of this (checked loosely), and every path
// and worker count must give the same bits (checked exactly).
TEST(CentredRmsProp, EveryPathAndWorkerCountGivesTheDefinitionsBits) {
  const float lr = 0.00025f, rho = 0.95f, eps = 0.01f;
  for (size_t count : kCounts) {
    SCOPED_TRACE(count);
    TestRng rng(count);
    std::vector<float> p0(count), d(count), g0(count), g20(count);
    testing::fill_uniform(rng, p0);
    testing::fill_uniform(rng, d);
    testing::fill_uniform(rng, g0, -0.1f, 0.1f);
    for (size_t i = 0; i < count; ++i)  // g2 >= g^2, as running averages keep it
      g20[i] = g0[i] * g0[i] + rng.uniform(0.0f, 0.2f);
    std::vector<float> want_p;
    for (KernelPath path : testing::paths_under_test()) {
      for (int workers : {1, 2, 3}) {
        SCOPED_TRACE(kernel_path_name(path));
        SCOPED_TRACE(workers);
        PathScope scope(path, workers);
        std::vector<float> p = p0, g = g0, g2 = g20;
        ASSERT_TRUE(
            f32_centred_rmsprop_step(count, lr, rho, eps, p.data(), d.data(), g.data(), g2.data())
                .ok());
        if (want_p.empty()) {
          want_p = p;
          for (size_t i = 0; i < count; i += 97) {
            const double gi = rho * double{g0[i]} + (1.0 - rho) * d[i];
            const double g2i = rho * double{g20[i]} + (1.0 - rho) * d[i] * d[i];
            const double want = p0[i] - lr * d[i] / std::sqrt(g2i - gi * gi + eps);
            EXPECT_NEAR(p[i], want, 1e-6 * (std::fabs(want) + 1e-3)) << i;
            EXPECT_NEAR(g[i], gi, 1e-6) << i;
            EXPECT_NEAR(g2[i], g2i, 1e-6) << i;
          }
        }
        EXPECT_TRUE(testing::same_bits(p, want_p));
      }
    }
  }
  EXPECT_EQ(f32_centred_rmsprop_step(3, lr, rho, eps, nullptr, nullptr, nullptr, nullptr).code(),
            StatusCode::kInvalidArgument);
}

// The frame conversion and the ReLU mask: every path and worker count (the mask splits over the
// pool from 65,536 elements) gives the scalar loop's bits, tails included, and the mask keeps NaN
// gradients only where the output is positive.
TEST(Elementwise, FromU8AndReluBackwardGiveTheSameBitsOnEveryPath) {
  for (size_t count : {size_t{1}, size_t{15}, size_t{16}, size_t{17}, size_t{7056}, size_t{7057},
                       size_t{409600}, size_t{65536 + 17}}) {
    SCOPED_TRACE(count);
    TestRng rng(count + 1);
    std::vector<uint8_t> bytes(count);
    for (uint8_t& b : bytes)
      b = static_cast<uint8_t>(rng.uniform_int(0, 255));
    std::vector<float> output(count), grad0(count);
    testing::fill_uniform(rng, output);
    testing::fill_uniform(rng, grad0);
    output[0] = 0.0f;
    if (count > 2) {
      output[1] = testing::quiet_nan();
      grad0[2] = testing::quiet_nan();
    }
    std::vector<float> want_frame(count), want_grad = grad0;
    for (size_t i = 0; i < count; ++i) {
      want_frame[i] = static_cast<float>(bytes[i]) * (1.0f / 255.0f);
      want_grad[i] = output[i] > 0.0f ? grad0[i] : 0.0f;
    }
    for (KernelPath path : testing::paths_under_test()) {
      for (int workers : {1, 2, 3}) {
        SCOPED_TRACE(kernel_path_name(path));
        SCOPED_TRACE(workers);
        PathScope scope(path, workers);
        std::vector<float> frame(count + 1, 7.0f);  // one past the end must survive
        ASSERT_TRUE(f32_from_u8(count, bytes.data(), 1.0f / 255.0f, frame.data()).ok());
        EXPECT_EQ(frame[count], 7.0f);
        frame.pop_back();
        EXPECT_TRUE(testing::same_bits(frame, want_frame));
        std::vector<float> grad = grad0;
        grad.push_back(7.0f);
        ASSERT_TRUE(f32_relu_backward(count, output.data(), grad.data()).ok());
        EXPECT_EQ(grad[count], 7.0f);
        grad.pop_back();
        EXPECT_TRUE(testing::same_bits(grad, want_grad));
      }
    }
  }
}

// The bias gradients' column sums: every path adds each column's rows in row order, as the
// plain loop below does, so the bits match; the shapes are the DQN's (conv1's 12,800 x 32 ...
// out's 32 x 4) and ragged widths around the 16-lane vectors and the 128-column blocks.
TEST(ColumnSum, EveryPathGivesThePlainLoopsBits) {
  const int shapes[][2] = {{12800, 32}, {2592, 64}, {1568, 64}, {32, 512}, {32, 4},
                           {1, 1},      {1, 17},    {3, 15},    {5, 16},   {7, 127},
                           {2, 128},    {9, 129},   {4, 300}};
  for (const auto& shape : shapes) {
    const int rows = shape[0], cols = shape[1];
    SCOPED_TRACE(::testing::Message() << rows << "x" << cols);
    TestRng rng(static_cast<uint64_t>(rows) * 1000 + cols);
    std::vector<float> grad(static_cast<size_t>(rows) * cols);
    testing::fill_uniform(rng, grad);
    std::vector<float> want(cols);
    for (int c = 0; c < cols; ++c) {
      float sum = grad[c];
      for (int r = 1; r < rows; ++r)
        sum += grad[static_cast<size_t>(r) * cols + c];
      want[c] = sum;
    }
    for (KernelPath path : testing::paths_under_test()) {
      SCOPED_TRACE(kernel_path_name(path));
      PathScope scope(path, 1);
      std::vector<float> sums(cols + 1, 7.0f);  // one past the end must survive
      ASSERT_TRUE(f32_column_sum(rows, cols, grad.data(), sums.data()).ok());
      EXPECT_EQ(sums[cols], 7.0f);
      sums.pop_back();
      EXPECT_TRUE(testing::same_bits(sums, want));
    }
  }
}

// A batch of frames, split over the pool: each frame lands at its own offset with the
// one-frame conversion's bits, for every path and worker count; a null frame is named.
TEST(Elementwise, FramesConvertLikeOneFrameAtATime) {
  constexpr size_t kCount = 84 * 84;
  for (int frames : {1, 2, 3, 32}) {
    SCOPED_TRACE(frames);
    TestRng rng(static_cast<uint64_t>(frames));
    std::vector<std::vector<uint8_t>> bytes(frames, std::vector<uint8_t>(kCount));
    std::vector<const uint8_t*> in(frames);
    for (int f = 0; f < frames; ++f) {
      for (uint8_t& b : bytes[f])
        b = static_cast<uint8_t>(rng.uniform_int(0, 255));
      in[f] = bytes[f].data();
    }
    std::vector<float> want(kCount * frames);
    for (int f = 0; f < frames; ++f) {
      for (size_t i = 0; i < kCount; ++i)
        want[f * kCount + i] = static_cast<float>(bytes[f][i]) * (1.0f / 255.0f);
    }
    for (KernelPath path : testing::paths_under_test()) {
      for (int workers : {1, 2, 3}) {
        SCOPED_TRACE(kernel_path_name(path));
        SCOPED_TRACE(workers);
        PathScope scope(path, workers);
        std::vector<float> out(kCount * frames + 1, 7.0f);
        ASSERT_TRUE(f32_from_u8_frames(frames, kCount, in.data(), 1.0f / 255.0f, out.data()).ok());
        EXPECT_EQ(out.back(), 7.0f);
        out.pop_back();
        EXPECT_TRUE(testing::same_bits(out, want));
      }
    }
  }
  std::vector<uint8_t> one(kCount);
  const uint8_t* with_null[2] = {one.data(), nullptr};
  std::vector<float> out(2 * kCount);
  EXPECT_NE(std::strstr(f32_from_u8_frames(2, kCount, with_null, 1.0f, out.data()).message(),
                        "frame 1 is null"),
            nullptr);
}

// Stacks of K frames (a frame history, conv1's K channels): pixel p of stack s's frame c at
// (s * pixels + p) * K + c, each the one-frame conversion's value, on every path and worker count,
// for K = 1..8 and pixel counts that end inside a conversion block; bad arguments named.
TEST(Elementwise, StacksInterleaveTheirFramesAsChannels) {
  for (size_t pixels : {size_t{1}, size_t{255}, size_t{257}, size_t{84 * 84}}) {
    for (int channels : {1, 2, 3, 4, 5, 8}) {
      SCOPED_TRACE(pixels);
      SCOPED_TRACE(channels);
      constexpr int kStacks = 5;
      TestRng rng(pixels * 16 + static_cast<size_t>(channels));
      const int frames = kStacks * channels;
      std::vector<std::vector<uint8_t>> bytes(frames, std::vector<uint8_t>(pixels));
      std::vector<const uint8_t*> in(frames);
      for (int f = 0; f < frames; ++f) {
        for (uint8_t& b : bytes[f])
          b = static_cast<uint8_t>(rng.uniform_int(0, 255));
        in[f] = bytes[f].data();
      }
      const size_t total = pixels * static_cast<size_t>(frames);
      std::vector<float> want(total);
      for (int s = 0; s < kStacks; ++s) {
        for (size_t p = 0; p < pixels; ++p) {
          for (int c = 0; c < channels; ++c) {
            want[(s * pixels + p) * channels + c] =
                static_cast<float>(bytes[s * channels + c][p]) * (1.0f / 255.0f);
          }
        }
      }
      for (KernelPath path : testing::paths_under_test()) {
        for (int workers : {1, 2, 3}) {
          SCOPED_TRACE(kernel_path_name(path));
          SCOPED_TRACE(workers);
          PathScope scope(path, workers);
          std::vector<float> out(total + 1, 7.0f);
          ASSERT_TRUE(
              f32_from_u8_stacks(kStacks, channels, pixels, in.data(), 1.0f / 255.0f, out.data())
                  .ok());
          EXPECT_EQ(out.back(), 7.0f);
          out.pop_back();
          EXPECT_TRUE(testing::same_bits(out, want));
        }
      }
    }
  }
  std::vector<uint8_t> one(16);
  const uint8_t* with_null[4] = {one.data(), one.data(), one.data(), nullptr};
  std::vector<float> out(64);
  EXPECT_NE(std::strstr(f32_from_u8_stacks(1, 4, 16, with_null, 1.0f, out.data()).message(),
                        "frame 3 is null"),
            nullptr);
  EXPECT_EQ(f32_from_u8_stacks(1, 9, 16, with_null, 1.0f, out.data()).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(f32_from_u8_stacks(1, 0, 16, with_null, 1.0f, out.data()).code(),
            StatusCode::kInvalidArgument);
}

// Every count 1..70 (each tail of the 4-, 8- and 16-lane vectors, and several whole vectors
// before it), primes, a frame (84 x 84) and its neighbours.
std::vector<size_t> ragged_counts() {
  std::vector<size_t> counts;
  for (size_t c = 1; c <= 70; ++c)
    counts.push_back(c);
  for (size_t c : {97, 101, 127, 131, 257, 1021, 4093, 7055, 7056, 7057})
    counts.push_back(c);
  return counts;
}

// Values the kernels' compares and selects must treat as the scalar loops do: signed zeros,
// NaN, infinities, tiny and ordinary numbers of both signs.
float special_value(TestRng& rng) {
  const float specials[] = {0.0f,   -0.0f,  testing::quiet_nan(), INFINITY, -INFINITY,
                            1e-40f, -1e-40f};
  return rng.uniform_int(0, 3) == 0 ? rng.pick(specials) : rng.uniform(-2.0f, 2.0f);
}

// The buffers start one float past an aligned one, so no vector load or store is aligned, and
// one float past the end is a sentinel that must survive.
constexpr float kSentinel = 7.0f;

// Elements [1, size - 1): a buffer without its misaligning first float and its sentinel.
std::vector<float> inner(const std::vector<float>& v) {
  return std::vector<float>(v.begin() + 1, v.end() - 1);
}

// The public entries on every path against the scalar functions (elementwise_internal.h), bit
// for bit, on ragged counts and misaligned buffers; NaN and signed zeros in the ReLU masks.
TEST(Elementwise, EveryPathGivesTheScalarFunctionsBitsOnRaggedCounts) {
  const float lr = 0.00025f, rho = 0.95f, eps = 0.01f;
  for (size_t count : ragged_counts()) {
    SCOPED_TRACE(count);
    TestRng rng(count + 1000);
    std::vector<uint8_t> bytes(count + 1);
    for (uint8_t& b : bytes)
      b = static_cast<uint8_t>(rng.uniform_int(0, 255));
    std::vector<float> output(count + 1), grad0(count + 1), d(count + 1), g0(count + 1),
        g20(count + 1), p0(count + 1);
    for (size_t i = 0; i <= count; ++i) {
      output[i] = special_value(rng);
      grad0[i] = special_value(rng);
      d[i] = rng.uniform(-1.0f, 1.0f);
      g0[i] = rng.uniform(-0.1f, 0.1f);
      g20[i] = g0[i] * g0[i] + rng.uniform(0.0f, 0.2f);
      p0[i] = rng.uniform(-1.0f, 1.0f);
    }
    // The references, from element 1 on (the misaligned start).
    std::vector<float> want_frame(count), want_grad(grad0.begin() + 1, grad0.end());
    std::vector<float> want_p(p0.begin() + 1, p0.end()), want_g(g0.begin() + 1, g0.end()),
        want_g2(g20.begin() + 1, g20.end());
    internal::f32_from_u8_scalar(count, bytes.data() + 1, 1.0f / 255.0f, want_frame.data());
    internal::f32_relu_backward_scalar(count, output.data() + 1, want_grad.data());
    internal::f32_centred_rmsprop_scalar(count, lr, rho, eps, want_p.data(), d.data() + 1,
                                         want_g.data(), want_g2.data());
    for (KernelPath path : testing::paths_under_test()) {
      SCOPED_TRACE(kernel_path_name(path));
      PathScope scope(path, 1);
      std::vector<float> frame(count + 2, kSentinel);
      ASSERT_TRUE(f32_from_u8(count, bytes.data() + 1, 1.0f / 255.0f, frame.data() + 1).ok());
      EXPECT_EQ(frame[count + 1], kSentinel);
      EXPECT_TRUE(testing::same_bits(inner(frame), want_frame));

      std::vector<float> grad = grad0;
      grad.push_back(kSentinel);
      ASSERT_TRUE(f32_relu_backward(count, output.data() + 1, grad.data() + 1).ok());
      EXPECT_EQ(grad[count + 1], kSentinel);
      EXPECT_TRUE(testing::same_bits(inner(grad), want_grad));

      std::vector<float> p = p0, g = g0, g2 = g20;
      for (std::vector<float>* v : {&p, &g, &g2})
        v->push_back(kSentinel);
      ASSERT_TRUE(f32_centred_rmsprop_step(count, lr, rho, eps, p.data() + 1, d.data() + 1,
                                           g.data() + 1, g2.data() + 1)
                      .ok());
      for (const std::vector<float>* v : {&p, &g, &g2})
        EXPECT_EQ(v->back(), kSentinel);
      EXPECT_TRUE(testing::same_bits(inner(p), want_p));
      EXPECT_TRUE(testing::same_bits(inner(g), want_g));
      EXPECT_TRUE(testing::same_bits(inner(g2), want_g2));
    }
  }
}

// Bias and ReLU in every combination, every width 1..70, primes and a frame's width, with NaN,
// infinities and signed zeros in the data and the bias: the scalar function's bits on every path.
TEST(BiasRelu, EveryPathGivesTheScalarFunctionsBits) {
  for (size_t width : ragged_counts()) {
    const int cols = static_cast<int>(width);
    for (int rows : {1, 3}) {
      SCOPED_TRACE(::testing::Message() << rows << "x" << cols);
      TestRng rng(width * 10 + static_cast<size_t>(rows));
      const size_t size = static_cast<size_t>(rows) * cols;
      std::vector<float> data0(size), bias(cols);
      for (float& v : data0)
        v = special_value(rng);
      for (float& v : bias)
        v = special_value(rng);
      for (int variant = 0; variant < 4; ++variant) {
        const float* b = variant & 1 ? bias.data() : nullptr;
        const bool relu = (variant & 2) != 0;
        SCOPED_TRACE(::testing::Message() << (b ? "bias" : "no bias") << (relu ? ", relu" : ""));
        std::vector<float> want = data0;
        internal::f32_bias_relu_scalar(rows, cols, b, relu, want.data());
        for (KernelPath path : testing::paths_under_test()) {
          SCOPED_TRACE(kernel_path_name(path));
          PathScope scope(path, 1);
          std::vector<float> data = data0;
          data.push_back(kSentinel);
          ASSERT_TRUE(f32_bias_relu(rows, cols, b, relu, data.data()).ok());
          EXPECT_EQ(data.back(), kSentinel);
          data.pop_back();
          EXPECT_TRUE(testing::same_bits(data, want));
        }
      }
    }
  }
}

// Column sums of every width 1..70 and primes past the 8-vector register block, NaN and
// infinity included: the scalar function's bits on every path.
TEST(ColumnSum, RaggedWidthsGiveTheScalarFunctionsBits) {
  std::vector<size_t> widths = ragged_counts();
  for (size_t w : {139, 149, 263, 521})
    widths.push_back(w);
  for (size_t width : widths) {
    const int cols = static_cast<int>(width);
    for (int rows : {1, 2, 5, 33}) {
      SCOPED_TRACE(::testing::Message() << rows << "x" << cols);
      TestRng rng(width * 100 + static_cast<size_t>(rows));
      std::vector<float> grad(static_cast<size_t>(rows) * cols);
      // One NaN payload and one sign of infinity: two different NaNs meeting in a sum may give
      // either's payload, whichever operand order the compiler picked for the scalar loop.
      const float specials[] = {testing::quiet_nan(), INFINITY, -0.0f, 1e-40f};
      for (float& v : grad)
        v = rng.uniform_int(0, 50) == 0 ? rng.pick(specials) : rng.uniform(-1.0f, 1.0f);
      std::vector<float> want(cols);
      internal::f32_column_sum_scalar(rows, cols, grad.data(), want.data());
      for (KernelPath path : testing::paths_under_test()) {
        SCOPED_TRACE(kernel_path_name(path));
        PathScope scope(path, 1);
        std::vector<float> sums(cols + 1, kSentinel);
        ASSERT_TRUE(f32_column_sum(rows, cols, grad.data(), sums.data()).ok());
        EXPECT_EQ(sums[cols], kSentinel);
        sums.pop_back();
        EXPECT_TRUE(testing::same_bits(sums, want));
      }
    }
  }
}

}  // namespace
}  // namespace rls::kernels
