// The Table I network against an independent double-precision implementation written here with
// direct loops (no kernels, no im2col), its gradients against central finite differences of that
// reference, and its memory contract (plan == high-water, no heap in forward/backward).
#include "models/network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <vector>

#include "kernels/kernel_path.h"
#include "models/optimizer.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/host/heap_guard.h"
#include "runtime/plan.h"
#include "runtime/rng.h"

namespace rls::models {
namespace {

constexpr int kActions = 4;

// A 64-byte-aligned region of the planned size, so arena offsets equal plan offsets.
struct Region {
  explicit Region(size_t size) : bytes(size) {
    const size_t rounded = (size + 63) / 64 * 64 + 64;
    data = static_cast<uint8_t*>(std::aligned_alloc(64, rounded));
  }
  ~Region() { std::free(data); }
  Region(const Region&) = delete;
  Region& operator=(const Region&) = delete;
  uint8_t* data;
  size_t bytes;
};

// A network with its own arena and scratch, bound exactly to its plan.
struct Bound {
  explicit Bound(const NetworkConfig& config, const char* prefix = "q")
      : region(plan_bytes(config, prefix)), arena(region.data, region.bytes) {
    bind_status = network.bind(config, prefix, arena);
    scratch.resize(Network::scratch_bytes(config) + 64);
  }
  static size_t plan_bytes(const NetworkConfig& config, const char* prefix) {
    Plan plan;
    Network::plan(config, prefix, plan);
    EXPECT_TRUE(plan.status().ok()) << plan.status().message();
    return plan.total_bytes();
  }
  Region region;
  Arena arena;
  Network network;
  Status bind_status;
  std::vector<uint8_t> scratch;
  void* scratch_data() { return scratch.data(); }
  size_t scratch_size() const { return scratch.size(); }
};

std::vector<uint8_t> random_frames(int count, uint64_t seed) {
  Rng rng(seed, 7);
  std::vector<uint8_t> frames(static_cast<size_t>(count) * kFrameBytes);
  for (uint8_t& pixel : frames)
    pixel = static_cast<uint8_t>(rng.next_u32() & 0xff);
  return frames;
}

std::vector<const uint8_t*> frame_pointers(const std::vector<uint8_t>& frames, int count) {
  std::vector<const uint8_t*> pointers(count);
  for (int b = 0; b < count; ++b)
    pointers[b] = frames.data() + static_cast<size_t>(b) * kFrameBytes;
  return pointers;
}

// ---- The double reference: direct loops in the documented layouts. ----

struct RefConv {
  int in_side, in_c, out_c, kernel, stride;
  int out_side() const { return (in_side - kernel) / stride + 1; }
};
const RefConv kRefConv[3] = {{84, 1, 32, 8, 4}, {20, 32, 64, 4, 2}, {9, 64, 64, 3, 1}};

// input NHWC [side][side][in_c] for one image; weights [out_c][k][k][in_c]; ReLU.
void ref_conv(const RefConv& c, const double* input, const double* w, const double* bias,
              double* output) {
  const int out = c.out_side();
  for (int oy = 0; oy < out; ++oy) {
    for (int ox = 0; ox < out; ++ox) {
      for (int oc = 0; oc < c.out_c; ++oc) {
        double sum = bias[oc];
        for (int ky = 0; ky < c.kernel; ++ky) {
          for (int kx = 0; kx < c.kernel; ++kx) {
            const double* in =
                input + ((oy * c.stride + ky) * c.in_side + (ox * c.stride + kx)) * c.in_c;
            const double* wk = w + ((oc * c.kernel + ky) * c.kernel + kx) * c.in_c;
            for (int ic = 0; ic < c.in_c; ++ic)
              sum += in[ic] * wk[ic];
          }
        }
        output[(oy * out + ox) * c.out_c + oc] = sum > 0.0 ? sum : 0.0;
      }
    }
  }
}

// q[b][a] for `batch` inputs with parameters `p` (the network's block, as doubles). Input b is
// the `history` frames b * history .. b * history + history - 1 of `frames`, oldest first, as
// conv1's channels.
void ref_forward(const std::vector<double>& p, const std::vector<uint8_t>& frames, int batch,
                 int actions, std::vector<double>* q, int history = 1) {
  size_t offsets[kTensorCount];
  for (int i = 0; i < kTensorCount; ++i)
    offsets[i] = Network::tensor(actions, history, i).offset;
  std::vector<double> x(static_cast<size_t>(kFrameBytes) * history), a1(20 * 20 * 32),
      a2(9 * 9 * 64), a3(7 * 7 * 64), h(512);
  RefConv conv1 = kRefConv[0];
  conv1.in_c = history;
  q->assign(static_cast<size_t>(batch) * actions, 0.0);
  for (int b = 0; b < batch; ++b) {
    for (int c = 0; c < history; ++c) {
      const uint8_t* frame = frames.data() + static_cast<size_t>(b * history + c) * kFrameBytes;
      for (int i = 0; i < kFrameBytes; ++i)
        x[static_cast<size_t>(i) * history + c] = frame[i] / 255.0;
    }
    ref_conv(conv1, x.data(), &p[offsets[0]], &p[offsets[1]], a1.data());
    ref_conv(kRefConv[1], a1.data(), &p[offsets[2]], &p[offsets[3]], a2.data());
    ref_conv(kRefConv[2], a2.data(), &p[offsets[4]], &p[offsets[5]], a3.data());
    for (int o = 0; o < 512; ++o) {
      double sum = p[offsets[7] + o];
      const double* w = &p[offsets[6] + static_cast<size_t>(o) * 3136];
      for (int i = 0; i < 3136; ++i)
        sum += w[i] * a3[i];  // a3 is H,W,C: fc1's input order
      h[o] = sum > 0.0 ? sum : 0.0;
    }
    for (int o = 0; o < actions; ++o) {
      double sum = p[offsets[9] + o];
      const double* w = &p[offsets[8] + static_cast<size_t>(o) * 512];
      for (int i = 0; i < 512; ++i)
        sum += w[i] * h[i];
      (*q)[static_cast<size_t>(b) * actions + o] = sum;
    }
  }
}

std::vector<double> as_double(const float* data, size_t count) {
  return std::vector<double>(data, data + count);
}

// ---- Tests ----

TEST(NetworkTest, ParameterCountAndTensorTable) {
  EXPECT_EQ(Network::parameter_count(4, 1), 1680036u);
  EXPECT_EQ(Network::parameter_count(6, 1), 1680036u + 2u * 513u);
  struct Expected {
    const char* name;
    int rank;
    int64_t shape[4];
  } expected[kTensorCount] = {
      {"conv1.weight", 4, {32, 8, 8, 1}},  {"conv1.bias", 1, {32}},
      {"conv2.weight", 4, {64, 4, 4, 32}}, {"conv2.bias", 1, {64}},
      {"conv3.weight", 4, {64, 3, 3, 64}}, {"conv3.bias", 1, {64}},
      {"fc1.weight", 2, {512, 3136}},      {"fc1.bias", 1, {512}},
      {"out.weight", 2, {kActions, 512}},  {"out.bias", 1, {kActions}},
  };
  size_t offset = 0;
  for (int i = 0; i < kTensorCount; ++i) {
    const ParameterTensor t = Network::tensor(kActions, 1, i);
    SCOPED_TRACE(expected[i].name);
    EXPECT_STREQ(t.name, expected[i].name);
    ASSERT_EQ(t.rank, expected[i].rank);
    size_t count = 1;
    for (int d = 0; d < t.rank; ++d) {
      EXPECT_EQ(t.shape[d], expected[i].shape[d]);
      count *= static_cast<size_t>(expected[i].shape[d]);
    }
    EXPECT_EQ(t.count, count);
    EXPECT_EQ(t.offset, offset);  // dense, in table order
    offset += t.count;
  }
  EXPECT_EQ(offset, Network::parameter_count(kActions, 1));
  EXPECT_EQ(Network::tensor(kActions, 1, 6).count * 100 / offset, 95u);  // fc1 is ~96%
  EXPECT_EQ(Network::tensor(kActions, 1, kTensorCount).name, nullptr);   // out of range: empty
}

TEST(NetworkTest, ValidateRejectsBadConfigs) {
  EXPECT_TRUE(Network::validate(NetworkConfig{}).ok());
  EXPECT_FALSE(Network::validate(NetworkConfig{0, 4, true}).ok());
  EXPECT_FALSE(Network::validate(NetworkConfig{32, 0, true}).ok());
  Plan plan;
  Network::plan(NetworkConfig{0, 4, true}, "q", plan);
  EXPECT_FALSE(plan.status().ok());
}

TEST(NetworkTest, PlanTotalEqualsArenaHighWater) {
  for (bool trainable : {true, false}) {
    for (int batch : {1, 3, 32}) {
      SCOPED_TRACE(testing::Message() << "trainable " << trainable << " batch " << batch);
      const NetworkConfig config{batch, kActions, trainable};
      Plan plan;
      Network::plan(config, "q_target", plan);
      ASSERT_TRUE(plan.status().ok());
      EXPECT_STREQ(plan.block(0).name, "q_target.parameters");
      if (trainable) {
        EXPECT_STREQ(plan.block(1).name, "q_target.gradients");
      }
      EXPECT_EQ(plan.block(0).bytes, Network::parameter_count(kActions, 1) * sizeof(float));
      Bound bound(config, "q_target");
      ASSERT_TRUE(bound.bind_status.ok()) << bound.bind_status.message();
      EXPECT_EQ(bound.arena.high_water(), plan.total_bytes());
      EXPECT_EQ(bound.arena.remaining(), 0u);
      EXPECT_EQ(bound.network.gradients() != nullptr, trainable);
      // A second bind is refused, and one byte short is an error with the numbers in it.
      Arena again(bound.region.data, bound.region.bytes);
      EXPECT_EQ(bound.network.bind(config, "q_target", again).code(),
                StatusCode::kFailedPrecondition);
      Network short_network;
      Arena short_arena(bound.region.data, plan.total_bytes() - 1);
      const Status status = short_network.bind(config, "q_target", short_arena);
      EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
      EXPECT_NE(std::strstr(status.message(), "q_target."), nullptr) << status.message();
    }
  }
}

TEST(NetworkTest, InitialisationMatchesReference) {
  Bound bound(NetworkConfig{1, kActions, false});
  ASSERT_TRUE(bound.bind_status.ok());
  Rng rng(42, 1);
  bound.network.initialise(rng);
  const float* p = bound.network.parameters();
  const double fan_in[kLayerCount] = {64, 512, 576, 3136, 512};
  for (int layer = 0; layer < kLayerCount; ++layer) {
    const bool output = layer == kLayerCount - 1;
    const ParameterTensor w = Network::tensor(kActions, 1, 2 * layer);
    const ParameterTensor b = Network::tensor(kActions, 1, 2 * layer + 1);
    SCOPED_TRACE(w.name);
    const double bound_value = (output ? 0.1 : 1.0) * std::sqrt(3.0 / fan_in[layer]);
    double low = 1e9, high = -1e9, sum = 0.0;
    for (size_t i = 0; i < w.count; ++i) {
      const double v = p[w.offset + i];
      low = std::min(low, v);
      high = std::max(high, v);
      sum += v;
    }
    EXPECT_GE(low, -bound_value * (1 + 1e-6));
    EXPECT_LE(high, bound_value * (1 + 1e-6));
    // Every tensor has >= 2,048 draws: the extremes come within 2% of the bound (a miss has
    // probability below 0.98^2048 ~ 1e-18).
    EXPECT_LT(low, -0.98 * bound_value);
    EXPECT_GT(high, 0.98 * bound_value);
    const double mean_sd = bound_value / std::sqrt(3.0 * static_cast<double>(w.count));
    EXPECT_LT(std::fabs(sum / static_cast<double>(w.count)), 5.0 * mean_sd);
    for (size_t i = 0; i < b.count; ++i) {
      ASSERT_EQ(p[b.offset + i], output ? 0.01f : 0.1f) << b.name << " " << i;
    }
  }
  // Same seed, same weights; another seed, other weights.
  Bound same(NetworkConfig{1, kActions, false});
  Rng rng_same(42, 1);
  same.network.initialise(rng_same);
  EXPECT_EQ(std::memcmp(same.network.parameters(), p,
                        Network::parameter_count(kActions, 1) * sizeof(float)),
            0);
  Rng rng_other(43, 1);
  same.network.initialise(rng_other);
  EXPECT_NE(std::memcmp(same.network.parameters(), p,
                        Network::parameter_count(kActions, 1) * sizeof(float)),
            0);
}

TEST(NetworkTest, CopyParametersGivesIdenticalBytes) {
  Bound source(NetworkConfig{2, kActions, true});
  Bound target(NetworkConfig{3, kActions, false});
  Rng rng(5, 1);
  source.network.initialise(rng);
  ASSERT_TRUE(target.network.copy_parameters_from(source.network).ok());
  EXPECT_EQ(std::memcmp(source.network.parameters(), target.network.parameters(),
                        Network::parameter_count(kActions, 1) * sizeof(float)),
            0);
  Bound other_actions(NetworkConfig{1, 3, false});
  EXPECT_EQ(other_actions.network.copy_parameters_from(source.network).code(),
            StatusCode::kInvalidArgument);
  Network unbound;
  EXPECT_EQ(unbound.copy_parameters_from(source.network).code(), StatusCode::kFailedPrecondition);
}

TEST(NetworkTest, ForwardMatchesDoubleReference) {
  constexpr int kBatch = 3;
  Bound bound(NetworkConfig{4, kActions, true});  // batch below max_batch on purpose
  ASSERT_TRUE(bound.bind_status.ok());
  Rng rng(11, 1);
  bound.network.initialise(rng);
  const std::vector<uint8_t> frames = random_frames(kBatch, 3);
  const std::vector<const uint8_t*> pointers = frame_pointers(frames, kBatch);
  float q[kBatch * kActions];
  ASSERT_TRUE(
      bound.network.forward(pointers.data(), kBatch, q, bound.scratch_data(), bound.scratch_size())
          .ok());
  const std::vector<double> p =
      as_double(bound.network.parameters(), Network::parameter_count(kActions, 1));
  std::vector<double> expected;
  ref_forward(p, frames, kBatch, kActions, &expected);
  for (int i = 0; i < kBatch * kActions; ++i) {
    EXPECT_NEAR(q[i], expected[i], 1e-5 + 1e-4 * std::fabs(expected[i])) << "q[" << i << "]";
  }
  // The outputs differ between images (the network is not degenerate).
  EXPECT_NE(q[0], q[kActions]);

  // An inference network (two ping-pong activation buffers) gives the same bits.
  Bound inference(NetworkConfig{kBatch, kActions, false});
  ASSERT_TRUE(inference.network.copy_parameters_from(bound.network).ok());
  float q_inference[kBatch * kActions];
  ASSERT_TRUE(inference.network
                  .forward(pointers.data(), kBatch, q_inference, inference.scratch_data(),
                           inference.scratch_size())
                  .ok());
  EXPECT_EQ(std::memcmp(q, q_inference, sizeof(q)), 0);
}

// The one-frame pass of the action choice (fully connected layers as matrix-vector products):
// within the same bound of the double reference as forward(), for a training and an inference
// network (the same bits on both), and the same greedy action as forward() on these frames.
TEST(NetworkTest, ForwardOneMatchesDoubleReference) {
  constexpr int kFrames = 3;
  Bound training(NetworkConfig{32, kActions, true});
  Bound inference(NetworkConfig{1, kActions, false});
  ASSERT_TRUE(training.bind_status.ok());
  ASSERT_TRUE(inference.bind_status.ok());
  Rng rng(12, 1);
  training.network.initialise(rng);
  ASSERT_TRUE(inference.network.copy_parameters_from(training.network).ok());
  const std::vector<uint8_t> frames = random_frames(kFrames, 4);
  const std::vector<double> p =
      as_double(training.network.parameters(), Network::parameter_count(kActions, 1));
  std::vector<double> expected;
  ref_forward(p, frames, kFrames, kActions, &expected);
  for (int b = 0; b < kFrames; ++b) {
    const uint8_t* frame = frames.data() + static_cast<size_t>(b) * kFrameBytes;
    float q[kActions], q_inference[kActions], q_batched[kActions];
    ASSERT_TRUE(
        training.network.forward_one(&frame, q, training.scratch_data(), training.scratch_size())
            .ok());
    ASSERT_TRUE(
        inference.network
            .forward_one(&frame, q_inference, inference.scratch_data(), inference.scratch_size())
            .ok());
    ASSERT_TRUE(training.network
                    .forward(&frame, 1, q_batched, training.scratch_data(), training.scratch_size())
                    .ok());
    for (int a = 0; a < kActions; ++a) {
      const double want = expected[static_cast<size_t>(b) * kActions + a];
      EXPECT_NEAR(q[a], want, 1e-5 + 1e-4 * std::fabs(want)) << "frame " << b << " action " << a;
      EXPECT_NEAR(q[a], q_batched[a], 1e-5 + 1e-4 * std::fabs(want));
    }
    EXPECT_EQ(std::memcmp(q, q_inference, sizeof(q)), 0);
  }
  EXPECT_EQ(training.network.forward_one(nullptr, nullptr, nullptr, 0).code(),
            StatusCode::kInvalidArgument);
}

// The ready callback of backward(): its ranges cover every parameter exactly once, a layer is
// reported only when backward has finished reading its weights (the callback overwrites them
// with NaN, which would reach every gradient computed later), and the gradients are those of a
// backward without a callback, bit for bit.
TEST(NetworkTest, BackwardReportsEachLayerOnceAfterItsLastRead) {
  constexpr int kBatch = 5;
  const size_t count = Network::parameter_count(kActions, 1);
  std::vector<float> plain_gradients;
  for (int with_callback = 0; with_callback < 2; ++with_callback) {
    Bound bound(NetworkConfig{kBatch, kActions, true});
    ASSERT_TRUE(bound.bind_status.ok());
    Rng rng(13, 1);
    bound.network.initialise(rng);
    const std::vector<uint8_t> frames = random_frames(kBatch, 5);
    const std::vector<const uint8_t*> pointers = frame_pointers(frames, kBatch);
    float q[kBatch * kActions];
    ASSERT_TRUE(bound.network
                    .forward(pointers.data(), kBatch, q, bound.scratch_data(), bound.scratch_size())
                    .ok());
    float grad_q[kBatch * kActions];
    for (int i = 0; i < kBatch * kActions; ++i)
      grad_q[i] = 0.1f * static_cast<float>(i % 7) - 0.3f;
    struct Seen {
      float* parameters;
      std::vector<int> times;  // how often each parameter was reported
      std::vector<size_t> offsets;
      static Status note(void* context, size_t offset, size_t n) {
        Seen& seen = *static_cast<Seen*>(context);
        seen.offsets.push_back(offset);
        for (size_t i = offset; i < offset + n; ++i) {
          ++seen.times[i];
          seen.parameters[i] = std::numeric_limits<float>::quiet_NaN();
        }
        return Status::Ok();
      }
    } seen{bound.network.parameters(), std::vector<int>(count, 0), {}};
    const Network::GradientsReady ready{Seen::note, &seen};
    ASSERT_TRUE(bound.network
                    .backward(grad_q, bound.scratch_data(), bound.scratch_size(),
                              with_callback == 1 ? &ready : nullptr)
                    .ok());
    const float* g = bound.network.gradients();
    if (with_callback == 0) {
      plain_gradients.assign(g, g + count);
      continue;
    }
    ASSERT_EQ(seen.offsets.size(), static_cast<size_t>(kLayerCount));
    EXPECT_EQ(seen.offsets.front(), Network::tensor(kActions, 1, 8).offset) << "output layer first";
    EXPECT_EQ(seen.offsets.back(), 0u) << "conv1 last";
    for (size_t i = 0; i < count; ++i)
      ASSERT_EQ(seen.times[i], 1) << "parameter " << i;
    EXPECT_EQ(std::memcmp(g, plain_gradients.data(), count * sizeof(float)), 0);
  }
}

// The gradients of a network whose input is `history` frames, against central differences of the
// double reference.
void expect_backward_matches_finite_differences(int history) {
  constexpr int kBatch = 2;
  Bound bound(NetworkConfig{kBatch, kActions, true, history});
  ASSERT_TRUE(bound.bind_status.ok());
  Rng rng(21, 1);
  bound.network.initialise(rng);
  // Scale up the output layer so that every layer's gradient is well above float noise.
  const ParameterTensor out_w = Network::tensor(kActions, history, 8);
  for (size_t i = 0; i < out_w.count; ++i)
    bound.network.parameters()[out_w.offset + i] *= 10.0f;

  const std::vector<uint8_t> frames = random_frames(kBatch * history, 9);
  const std::vector<const uint8_t*> pointers = frame_pointers(frames, kBatch * history);
  // L = sum c[b][a] q[b][a] with fixed random c: dL/dq = c.
  float c[kBatch * kActions];
  Rng crng(4, 2);
  for (float& value : c)
    value = crng.uniform_float(-1.0f, 1.0f);
  float q[kBatch * kActions];
  ASSERT_TRUE(
      bound.network.forward(pointers.data(), kBatch, q, bound.scratch_data(), bound.scratch_size())
          .ok());
  ASSERT_TRUE(bound.network.backward(c, bound.scratch_data(), bound.scratch_size()).ok());
  const size_t count = Network::parameter_count(kActions, history);
  const std::vector<double> analytic = as_double(bound.network.gradients(), count);

  // Backward overwrites: a second forward/backward gives the same gradients, not twice them.
  ASSERT_TRUE(
      bound.network.forward(pointers.data(), kBatch, q, bound.scratch_data(), bound.scratch_size())
          .ok());
  ASSERT_TRUE(bound.network.backward(c, bound.scratch_data(), bound.scratch_size()).ok());
  const std::vector<float> first(analytic.begin(), analytic.end());
  EXPECT_EQ(std::memcmp(bound.network.gradients(), first.data(), count * sizeof(float)), 0);

  std::vector<double> p = as_double(bound.network.parameters(), count);
  auto loss = [&](const std::vector<double>& params) {
    std::vector<double> out;
    ref_forward(params, frames, kBatch, kActions, &out, history);
    double sum = 0.0;
    for (int i = 0; i < kBatch * kActions; ++i)
      sum += c[i] * out[i];
    return sum;
  };

  Rng pick(77, 3);
  int checked_nonzero = 0;
  for (int index = 0; index < kTensorCount; ++index) {
    const ParameterTensor t = Network::tensor(kActions, history, index);
    SCOPED_TRACE(t.name);
    double max_abs = 0.0;
    for (size_t i = 0; i < t.count; ++i)
      max_abs = std::max(max_abs, std::fabs(analytic[t.offset + i]));
    ASSERT_GT(max_abs, 0.0);
    // Biases of conv1 and fc1 get more samples: they sum over every position / unit.
    const int samples = (index == 1 || index == 7) ? 8 : 5;
    for (int s = 0; s < samples; ++s) {
      // The first element plus uniform picks: every part of the layout can be hit.
      const size_t i =
          s == 0 ? t.offset : t.offset + pick.uniform_below(static_cast<uint32_t>(t.count));
      const double h = 1e-5 * std::max(1.0, std::fabs(p[i]));
      const double saved = p[i];
      p[i] = saved + h;
      const double plus = loss(p);
      p[i] = saved - h;
      const double minus = loss(p);
      p[i] = saved;
      const double numeric = (plus - minus) / (2.0 * h);
      // Float accumulation over up to 3,136-term sums (and 800-position bias sums): relative
      // 1e-3 of the value plus 1e-4 of the tensor's largest gradient.
      const double tolerance = 1e-3 * std::fabs(numeric) + 1e-4 * max_abs;
      EXPECT_NEAR(analytic[i], numeric, tolerance) << "parameter " << i - t.offset;
      if (std::fabs(numeric) > 1e-2 * max_abs) ++checked_nonzero;
    }
  }
  EXPECT_GE(checked_nonzero, 20);  // the comparison is not all zeros
}

TEST(NetworkTest, BackwardMatchesFiniteDifferences) {
  expect_backward_matches_finite_differences(1);
}

// K = 4 frames as conv1's channels (--history 4): conv1's weight gradient sums over each channel.
TEST(NetworkTest, BackwardWithAHistoryOfFourFramesMatchesFiniteDifferences) {
  expect_backward_matches_finite_differences(4);
}

// The forward pass over stacks of K = 4 frames (interleaved as conv1's NHWC channels) against the
// double reference, batched and one input at a time.
TEST(NetworkTest, ForwardOnAHistoryOfFourFramesMatchesDoubleReference) {
  constexpr int kHistory = 4;
  constexpr int kBatch = 3;
  Bound training(NetworkConfig{kBatch, kActions, true, kHistory});
  Bound inference(NetworkConfig{kBatch, kActions, false, kHistory});
  ASSERT_TRUE(training.bind_status.ok());
  ASSERT_TRUE(inference.bind_status.ok());
  Rng rng(5, 1);
  training.network.initialise(rng);
  ASSERT_TRUE(inference.network.copy_parameters_from(training.network).ok());
  const std::vector<uint8_t> frames = random_frames(kBatch * kHistory, 13);
  const std::vector<const uint8_t*> pointers = frame_pointers(frames, kBatch * kHistory);
  const std::vector<double> p =
      as_double(training.network.parameters(), Network::parameter_count(kActions, kHistory));
  std::vector<double> expected;
  ref_forward(p, frames, kBatch, kActions, &expected, kHistory);
  float q[kBatch * kActions];
  ASSERT_TRUE(
      training.network
          .forward(pointers.data(), kBatch, q, training.scratch_data(), training.scratch_size())
          .ok());
  for (int i = 0; i < kBatch * kActions; ++i)
    EXPECT_NEAR(q[i], expected[static_cast<size_t>(i)], 1e-5 + 1e-4 * std::fabs(expected[i]));
  for (int b = 0; b < kBatch; ++b) {
    float one[kActions];
    ASSERT_TRUE(inference.network
                    .forward_one(pointers.data() + b * kHistory, one, inference.scratch_data(),
                                 inference.scratch_size())
                    .ok());
    for (int a = 0; a < kActions; ++a) {
      const double want = expected[static_cast<size_t>(b * kActions + a)];
      EXPECT_NEAR(one[a], want, 1e-5 + 1e-4 * std::fabs(want));
    }
  }
  // A history of K frames has conv1's 2,048 weights a frame: 3 frames more than Table I's.
  EXPECT_EQ(Network::parameter_count(kActions, kHistory),
            Network::parameter_count(kActions, 1) + 3u * 32u * 8u * 8u);
  NetworkConfig too_long{kBatch, kActions, true, 9};
  EXPECT_FALSE(Network::validate(too_long).ok());
}

TEST(NetworkTest, ForwardAndBackwardMakeNoHeapAllocations) {
  constexpr int kBatch = 4;
  Bound bound(NetworkConfig{kBatch, kActions, true});
  ASSERT_TRUE(bound.bind_status.ok());
  Rng rng(1, 1);
  bound.network.initialise(rng);
  const std::vector<uint8_t> frames = random_frames(kBatch, 1);
  const std::vector<const uint8_t*> pointers = frame_pointers(frames, kBatch);
  float q[kBatch * kActions];
  float grad[kBatch * kActions] = {1, 0, 0, -1, 0, 1, 0, 0, 0, 0, 0.5f, 0, 0, 0, 0, 2};
  const uint64_t before = heap_guard::allocation_count();
  for (int round = 0; round < 2; ++round) {
    ASSERT_TRUE(bound.network
                    .forward(pointers.data(), kBatch, q, bound.scratch_data(), bound.scratch_size())
                    .ok());
    ASSERT_TRUE(bound.network.backward(grad, bound.scratch_data(), bound.scratch_size()).ok());
  }
  EXPECT_EQ(heap_guard::allocation_count(), before);
}

TEST(NetworkTest, CallErrorsAreStatuses) {
  Bound bound(NetworkConfig{2, kActions, false});
  ASSERT_TRUE(bound.bind_status.ok());
  const std::vector<uint8_t> frames = random_frames(3, 1);
  const std::vector<const uint8_t*> pointers = frame_pointers(frames, 3);
  float q[3 * kActions];
  float grad[3 * kActions] = {};
  EXPECT_EQ(bound.network.forward(pointers.data(), 3, q, bound.scratch_data(), bound.scratch_size())
                .code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(bound.network.forward(pointers.data(), 0, q, bound.scratch_data(), bound.scratch_size())
                .code(),
            StatusCode::kInvalidArgument);
  ASSERT_TRUE(
      bound.network.forward(pointers.data(), 2, q, bound.scratch_data(), bound.scratch_size())
          .ok());
  EXPECT_EQ(bound.network.backward(grad, bound.scratch_data(), bound.scratch_size()).code(),
            StatusCode::kFailedPrecondition);  // inference network

  Bound trainable(NetworkConfig{2, kActions, true});
  EXPECT_EQ(
      trainable.network.backward(grad, trainable.scratch_data(), trainable.scratch_size()).code(),
      StatusCode::kFailedPrecondition);  // no forward yet
  Network unbound;
  EXPECT_EQ(unbound.forward(pointers.data(), 1, q, nullptr, 0).code(),
            StatusCode::kFailedPrecondition);
  // Too little scratch is reported, not overrun.
  if (Network::scratch_bytes(NetworkConfig{2, kActions, false}) > 0) {
    EXPECT_FALSE(bound.network.forward(pointers.data(), 2, q, bound.scratch_data(), 0).ok());
  }
}

}  // namespace
}  // namespace rls::models
