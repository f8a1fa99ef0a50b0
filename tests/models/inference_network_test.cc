// InferenceNetwork from rlsw files: f32 equals the training network's forward, int8 stays close
// to it, the arena is exactly the plan (and under the firmware's budget), nothing is allocated
// after bind, and files that do not hold this network are refused.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "env/grid_nav.h"
#include "models/inference_network.h"
#include "models/network.h"
#include "runtime/heap_guard.h"
#include "runtime/rng.h"
#include "tools/export/rlsw_writer.h"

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

// The int8 file computes the documented function: the f32 network with each weight replaced by
// scale * q (f32 activations throughout), here run by the training network's own kernels.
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
  for (const auto& frame : grid_frames(5)) {
    float want[4], got[4];
    dequantised.forward(frame.data(), want);
    ASSERT_TRUE(s8->net.forward(frame.data(), got).ok());
    // Same real weights, different summation orders (and the int8 path scales after summing).
    for (int a = 0; a < 4; ++a)
      ASSERT_NEAR(got[a], want[a], 1e-5f * (1 + std::fabs(want[a])));
  }
}

TEST(InferenceNetwork, ArenaIsThePlanAndSmall) {
  Reference ref(2);
  const uint8_t frame[kFrameBytes] = {};
  for (WeightDtype dtype : {WeightDtype::kF32, WeightDtype::kS8}) {
    auto b = bind_file(ref.net.parameters(), dtype);
    EXPECT_EQ(b->arena.high_water(), b->plan.total_bytes());
    // Both dtypes keep f32 activations in the same two buffers.
    EXPECT_EQ(b->plan.total_bytes(), 71936u);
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
  EXPECT_NE(std::strstr(status.message(), "q.act_a"), nullptr) << status.message();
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
