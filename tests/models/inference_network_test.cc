// InferenceNetwork from rlsw files: f32 equals the training network's forward, int8 stays close
// to it, the arena is exactly the plan (and under the firmware's budget), nothing is allocated
// after bind, and files that do not hold this network are refused.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "env/grid_nav.h"
#include "kernels/kernel_path.h"
#include "models/inference_network.h"
#include "models/network.h"
#include "runtime/heap_guard.h"
#include "runtime/rng.h"
#include "tools/common/rlsw_writer.h"

namespace rls::models {
namespace {

// A training-layout network (inference config) with the reference initialisation.
struct Reference {
  Plan plan;
  std::vector<uint8_t> region;
  Arena arena;
  Network net;
  std::vector<uint8_t> scratch;
  explicit Reference(uint64_t seed) {
    NetworkConfig config;
    config.max_batch = 1;
    config.trainable = false;
    Network::plan(config, "ref", plan);
    region.resize(plan.total_bytes() + 64);
    void* base = region.data() + (64 - reinterpret_cast<uintptr_t>(region.data()) % 64) % 64;
    arena = Arena(base, plan.total_bytes());
    EXPECT_TRUE(net.bind(config, "ref", arena).ok());
    Rng rng(seed, 1);
    net.initialise(rng);
    scratch.resize(Network::scratch_bytes(config) + 64);
  }
  void forward(const uint8_t* frame, float* q) {
    const uint8_t* frames[1] = {frame};
    void* s = scratch.data() + (64 - reinterpret_cast<uintptr_t>(scratch.data()) % 64) % 64;
    ASSERT_TRUE(net.forward(frames, 1, q, s, scratch.size() - 64).ok());
  }
};

struct Bound {
  std::vector<uint8_t> bytes;
  WeightFile file;
  Plan plan;
  std::vector<uint8_t> region;
  Arena arena;
  InferenceNetwork net;
};

std::unique_ptr<Bound> bind_file(const float* parameters, WeightDtype dtype) {
  auto b = std::make_unique<Bound>();
  EXPECT_TRUE(exporter::build_rlsw(parameters, 4, dtype, &b->bytes).ok());
  EXPECT_TRUE(WeightFile::open(b->bytes.data(), b->bytes.size(), &b->file).ok());
  InferenceNetwork::plan(b->file, "q", b->plan);
  EXPECT_TRUE(b->plan.status().ok());
  b->region.resize(b->plan.total_bytes() + 64);
  void* base = b->region.data() + (64 - reinterpret_cast<uintptr_t>(b->region.data()) % 64) % 64;
  b->arena = Arena(base, b->plan.total_bytes());
  EXPECT_TRUE(b->net.bind(b->file, "q", b->arena).ok());
  return b;
}

std::vector<std::vector<uint8_t>> grid_frames(int size) {
  GridNav grid;
  EXPECT_TRUE(GridNav::create(GridConfig::paper(size), &grid).ok());
  std::vector<std::vector<uint8_t>> frames;
  for (int32_t x = 0; x < size; ++x)
    for (int32_t y = 0; y < size; ++y) {
      EXPECT_TRUE(grid.place(x, y).ok());
      frames.emplace_back(kFrameBytes);
      grid.observe(frames.back().data());
    }
  return frames;
}

TEST(InferenceNetwork, F32FileMatchesTheTrainingNetwork) {
  Reference ref(4);
  auto f32 = bind_file(ref.net.parameters(), WeightDtype::kF32);
  EXPECT_EQ(f32->net.dtype(), WeightDtype::kF32);
  EXPECT_EQ(f32->net.actions(), 4);
  for (const auto& frame : grid_frames(5)) {
    float want[4], got[4];
    ref.forward(frame.data(), want);
    ASSERT_TRUE(f32->net.forward(frame.data(), got).ok());
    // Same products, different summation order (im2col GEMM vs direct): a few ulps of |Q| ~ 0.1
    // after five layers.
    for (int a = 0; a < 4; ++a)
      ASSERT_NEAR(got[a], want[a], 1e-5f * (1 + std::fabs(want[a])));
  }
}

TEST(InferenceNetwork, Int8FileStaysCloseToF32) {
  Reference ref(6);
  auto f32 = bind_file(ref.net.parameters(), WeightDtype::kF32);
  auto s8 = bind_file(ref.net.parameters(), WeightDtype::kS8);
  EXPECT_EQ(s8->net.dtype(), WeightDtype::kS8);
  double max_diff = 0, max_q = 0;
  for (const auto& frame : grid_frames(6)) {
    float q32[4], q8[4];
    ASSERT_TRUE(f32->net.forward(frame.data(), q32).ok());
    ASSERT_TRUE(s8->net.forward(frame.data(), q8).ok());
    for (int a = 0; a < 4; ++a) {
      max_diff = std::fmax(max_diff, std::fabs(q8[a] - q32[a]));
      max_q = std::fmax(max_q, std::fabs(q32[a]));
    }
  }
  // 8-bit weights (plain rounding), f32 activations: under 1% of the output's scale.
  EXPECT_LT(max_diff, 0.02 * max_q + 1e-4) << max_diff << " of " << max_q;
  EXPECT_GT(max_diff, 0.0);  // it really is a different computation
}

// The int8 runtime's function as docs/FORMAT.md states it, written out here with plain loops and
// int64 sums (independent of kernels/): int16 activations quantised per tensor on each frame,
// exact integer sums, the f32 epilogue.
struct W8A16Layer {
  int in_side, in_c, out_c, kernel, stride;  // a dense layer: in_side 1, kernel 1
};
constexpr W8A16Layer kW8A16Layers[5] = {{84, 1, 32, 8, 4},
                                        {20, 32, 64, 4, 2},
                                        {9, 64, 64, 3, 1},
                                        {1, 3136, 512, 1, 1},
                                        {1, 512, 4, 1, 1}};

void w8a16_forward(const WeightFile& file, const uint8_t* frame, float* q_out) {
  std::vector<int32_t> x(frame, frame + kFrameBytes);
  float x_scale = 1.0f / 255.0f;
  for (int l = 0; l < 5; ++l) {
    const W8A16Layer& L = kW8A16Layers[l];
    const WeightTensor& w = file.tensor(2 * l);
    const float* bias = file.tensor(2 * l + 1).f32();
    const int out_side = (L.in_side - L.kernel) / L.stride + 1;
    const int patch = L.kernel * L.kernel * L.in_c;
    std::vector<float> y(static_cast<size_t>(out_side) * out_side * L.out_c);
    for (int oy = 0; oy < out_side; ++oy)
      for (int ox = 0; ox < out_side; ++ox)
        for (int oc = 0; oc < L.out_c; ++oc) {
          int64_t sum = 0;
          for (int ky = 0; ky < L.kernel; ++ky)
            for (int kx = 0; kx < L.kernel; ++kx)
              for (int ic = 0; ic < L.in_c; ++ic)
                sum +=
                    int64_t{
                        x[((oy * L.stride + ky) * L.in_side + ox * L.stride + kx) * L.in_c + ic]} *
                    w.s8()[static_cast<size_t>(oc) * patch + (ky * L.kernel + kx) * L.in_c + ic];
          EXPECT_LT(std::llabs(sum), int64_t{1} << 31);
          float v = static_cast<float>(sum) * (x_scale * w.scales[oc]) + bias[oc];
          if (l < 4 && !(v > 0)) v = 0;
          y[(static_cast<size_t>(oy) * out_side + ox) * L.out_c + oc] = v;
        }
    if (l == 4) {
      for (int a = 0; a < 4; ++a)
        q_out[a] = y[a];
      return;
    }
    // Next layer's k = its patch: the largest integer keeping 127 * k * q_max < 2^31.
    const W8A16Layer& next = kW8A16Layers[l + 1];
    const int64_t k = int64_t{next.kernel} * next.kernel * next.in_c;
    const int q_max = static_cast<int>(std::min<int64_t>(32767, 2147483647 / (127 * k)));
    float m = 0;
    for (float v : y)
      m = std::fmax(m, std::fabs(v));
    x.assign(y.size(), 0);
    x_scale = 1.0f;
    if (m > 0) {
      x_scale = m / static_cast<float>(q_max);
      const float inverse = static_cast<float>(q_max) / m;
      for (size_t i = 0; i < y.size(); ++i)
        x[i] = std::min(q_max, static_cast<int>(y[i] * inverse + 0.5f));  // y >= 0 after ReLU
    }
  }
}

TEST(InferenceNetwork, Int8FileIsTheDocumentedW8A16Function) {
  Reference ref(8);
  auto s8 = bind_file(ref.net.parameters(), WeightDtype::kS8);
  using kernels::KernelPath;
  for (KernelPath path :
       {KernelPath::kScalar, KernelPath::kAvx2Fma, KernelPath::kAvx512, KernelPath::kNeon}) {
    if (!kernels::kernel_path_supported(path)) continue;
    ASSERT_TRUE(kernels::set_kernel_path(path).ok());
    for (const auto& frame : grid_frames(5)) {
      float want[4], got[4];
      w8a16_forward(s8->file, frame.data(), want);
      ASSERT_TRUE(s8->net.forward(frame.data(), got).ok());
      for (int a = 0; a < 4; ++a)  // integer sums and one f32 epilogue: the same bits
        ASSERT_EQ(got[a], want[a]) << kernels::kernel_path_name(path);
    }
  }
  ASSERT_TRUE(kernels::set_kernel_path(kernels::default_kernel_path()).ok());
}

// And that function is the f32 network of the dequantised weights (scale * q), up to the int16
// activations: each tensor is rounded to half a step of its own range, 1/65,534 of it for conv2's
// and the output layer's inputs, 1/58,712 for conv3's and 1/10,784 (9.3e-5) for fc1's.
TEST(InferenceNetwork, Int8FileIsTheNetworkOfItsDequantisedWeights) {
  Reference ref(8);
  auto s8 = bind_file(ref.net.parameters(), WeightDtype::kS8);
  Reference dequantised(8);
  float* p = dequantised.net.parameters();
  for (int i = 0; i < kTensorCount; i += 2) {
    const ParameterTensor t = Network::tensor(4, i);
    const WeightTensor& view = s8->file.tensor(i);
    ASSERT_EQ(view.dtype, WeightDtype::kS8);
    const size_t cols = t.count / static_cast<size_t>(t.shape[0]);
    for (size_t k = 0; k < t.count; ++k)
      p[t.offset + k] = view.scales[k / cols] * static_cast<float>(view.s8()[k]);
  }
  double worst = 0;
  for (const auto& frame : grid_frames(5)) {
    float want[4], got[4];
    dequantised.forward(frame.data(), want);
    ASSERT_TRUE(s8->net.forward(frame.data(), got).ok());
    // The f32 path's 1e-5 of summation order, plus the activations' rounding (about 1e-4 of a
    // tensor's range at most, at fc1's input) carried to Q.
    for (int a = 0; a < 4; ++a) {
      ASSERT_NEAR(got[a], want[a], 1e-4f * (1 + std::fabs(want[a])));
      worst = std::fmax(worst, std::fabs(got[a] - want[a]));
    }
  }
  EXPECT_GT(worst, 0.0);  // int16 activations are a different computation from f32 ones
}

TEST(InferenceNetwork, ArenaIsThePlanAndSmall) {
  Reference ref(2);
  const uint8_t frame[kFrameBytes] = {};
  for (WeightDtype dtype : {WeightDtype::kF32, WeightDtype::kS8}) {
    auto b = bind_file(ref.net.parameters(), dtype);
    EXPECT_EQ(b->arena.high_water(), b->plan.total_bytes());
    // f32: two f32 ping-pong buffers. int8: conv1's f32 output, its int16 copy and 6,272 B of
    // scratch (inference_network.h).
    EXPECT_EQ(b->plan.total_bytes(), dtype == WeightDtype::kF32 ? 71936u : 83072u);
    // Forward allocates nothing, from the arena or the heap.
    const uint64_t before = heap_guard::allocation_count();
    float q[4];
    for (int i = 0; i < 3; ++i)
      ASSERT_TRUE(b->net.forward(frame, q).ok());
    EXPECT_EQ(heap_guard::allocation_count(), before);
    EXPECT_EQ(b->arena.used(), b->plan.total_bytes());
    EXPECT_TRUE(std::isfinite(q[0]));
  }
}

TEST(InferenceNetwork, RefusesFilesOfAnotherNetworkAndMisuse) {
  // A well-formed file whose tensors are not the DQN's.
  std::vector<float> w(4 * 2 * 2 * 3, 0.5f);
  const exporter::RlswTensorInput tensors[] = {{"conv1.weight", 4, {4, 2, 2, 3}, w.data(), true}};
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(exporter::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, tensors,
                                           1, &bytes)
                  .ok());
  WeightFile file;
  ASSERT_TRUE(WeightFile::open(bytes.data(), bytes.size(), &file).ok());
  Status status = InferenceNetwork::check(file);
  EXPECT_STREQ(status.message(), "weights: expected 10 tensors, found 1");
  Plan plan;
  InferenceNetwork::plan(file, "q", plan);
  EXPECT_FALSE(plan.status().ok());
  uint8_t region[256];
  Arena arena(region, sizeof(region));
  InferenceNetwork net;
  EXPECT_FALSE(net.bind(file, "q", arena).ok());
  float q[4];
  const uint8_t frame[kFrameBytes] = {};
  EXPECT_EQ(net.forward(frame, q).code(), StatusCode::kFailedPrecondition);

  // The right file, an arena too small: a Status naming the block.
  Reference ref(1);
  std::vector<uint8_t> good;
  ASSERT_TRUE(exporter::build_rlsw(ref.net.parameters(), 4, WeightDtype::kS8, &good).ok());
  WeightFile good_file;
  ASSERT_TRUE(WeightFile::open(good.data(), good.size(), &good_file).ok());
  status = net.bind(good_file, "q", arena);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(status.message(), "q.act_f32"), nullptr) << status.message();
  WeightFile unopened;
  EXPECT_EQ(InferenceNetwork::check(unopened).code(), StatusCode::kFailedPrecondition);
}

TEST(InferenceNetwork, OtherActionCountsWork) {
  // Network::tensor() sizes the output layer by the action count; so does the file.
  const int actions = 3;
  std::vector<float> parameters(Network::parameter_count(actions), 0.01f);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(exporter::build_rlsw(parameters.data(), actions, WeightDtype::kF32, &bytes).ok());
  WeightFile file;
  ASSERT_TRUE(WeightFile::open(bytes.data(), bytes.size(), &file).ok());
  ASSERT_TRUE(InferenceNetwork::check(file).ok());
  EXPECT_EQ(file.header().actions, 3u);
  const float q[3] = {0.5f, 0.7f, 0.7f};
  EXPECT_EQ(InferenceNetwork::greedy(q, 3), 1);  // first maximum
}

}  // namespace
}  // namespace rls::models
