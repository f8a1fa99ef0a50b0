// InferenceNetwork from rlsw files: f32 equals the training network's forward, int8 stays close
// to it, the arena is exactly the plan (and under the firmware's budget), nothing is allocated
// after bind, and files that do not hold this network are refused. At K = 4 frames of history the
// network's own ring gives the stacks the training network is fed (an episode's first frame
// fills all K), and a trained agent's int8 file picks its f32 network's actions.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "env/grid_nav.h"
#include "kernels/kernel_path.h"
#include "models/export/rlsw_writer.h"
#include "models/inference_network.h"
#include "models/network.h"
#include "runtime/crc32.h"
#include "runtime/host/heap_guard.h"
#include "runtime/rng.h"
#include "tests/models/inference_test_support.h"
#include "tools/common/task_stacks.h"

namespace rls::models {
namespace {

using namespace inference_test;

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
    const ParameterTensor t = Network::tensor(4, 1, i);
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
  const models::RlswTensorInput tensors[] = {{"conv1.weight", 4, {4, 2, 2, 3}, w.data(), true}};
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(
      models::build_rlsw_tensors(WeightArch::kNatureDqn84, WeightDtype::kS8, 4, tensors, 1, &bytes)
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
  ASSERT_TRUE(models::build_rlsw(ref.net.parameters(), 4, WeightDtype::kS8, &good).ok());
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
  std::vector<float> parameters(Network::parameter_count(actions, 1), 0.01f);
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(models::build_rlsw(parameters.data(), actions, WeightDtype::kF32, &bytes).ok());
  WeightFile file;
  ASSERT_TRUE(WeightFile::open(bytes.data(), bytes.size(), &file).ok());
  ASSERT_TRUE(InferenceNetwork::check(file).ok());
  EXPECT_EQ(file.header().actions, 3u);
  const float q[3] = {0.5f, 0.7f, 0.7f};
  EXPECT_EQ(InferenceNetwork::greedy(q, 3), 1);  // first maximum
}

// The stack at step t of an episode, by hand: its first frame fills the history, then each step's
// frame pushes out the oldest (oldest first).
std::vector<const uint8_t*> stack_at(const std::vector<const uint8_t*>& episode, int t, int k) {
  std::vector<const uint8_t*> stack(static_cast<size_t>(k));
  for (int c = 0; c < k; ++c)
    stack[static_cast<size_t>(c)] = episode[static_cast<size_t>(std::max(0, t - (k - 1) + c))];
  return stack;
}

// Two episodes of grid frames (indices into grid_frames(5)): one from cell 1 along the teacher's
// route and a step back, then one from elsewhere, whose first frame must refill the history.
const std::vector<std::vector<int>> kEpisodes = {{0, 5, 6, 11, 12, 17, 12, 18, 23}, {8, 3, 2, 7}};

TEST(InferenceNetwork, History4F32FileFollowsTheTrainingNetworkOnHandBuiltStacks) {
  constexpr int k = 4;
  Reference ref(5, k);
  auto f32 = bind_file(ref.net.parameters(), WeightDtype::kF32, k);
  EXPECT_EQ(f32->net.history(), k);
  const auto frames = grid_frames(5);
  for (const auto& episode : kEpisodes) {
    std::vector<const uint8_t*> seen;
    for (int i : episode)
      seen.push_back(frames[static_cast<size_t>(i)].data());
    for (int t = 0; t < static_cast<int>(seen.size()); ++t) {
      const std::vector<const uint8_t*> stack = stack_at(seen, t, k);
      float batch[4], one[4], got[4], again[4];
      ref.forward_stack(stack.data(), batch);
      ref.forward_one(stack.data(), one);
      ASSERT_TRUE(f32->net.forward(seen[static_cast<size_t>(t)], t == 0, got).ok());
      // The same stack handed over whole: the same input bytes, so the same bits.
      ASSERT_TRUE(f32->net.forward_stack(stack.data(), again).ok());
      for (int a = 0; a < 4; ++a) {
        ASSERT_NEAR(got[a], batch[a], 1e-5f * (1 + std::fabs(batch[a]))) << t;
        ASSERT_NEAR(got[a], one[a], 1e-5f * (1 + std::fabs(one[a]))) << t;
        ASSERT_EQ(got[a], again[a]) << t;
      }
    }
  }
}

TEST(InferenceNetwork, History4Int8FileIsTheW8A16FunctionOfTheStacksOnEveryPath) {
  constexpr int k = 4;
  Reference ref(7, k);
  auto s8 = bind_file(ref.net.parameters(), WeightDtype::kS8, k);
  const auto frames = grid_frames(5);
  std::vector<uint8_t> input(static_cast<size_t>(kFrameBytes) * k);
  using kernels::KernelPath;
  for (KernelPath path :
       {KernelPath::kScalar, KernelPath::kAvx2Fma, KernelPath::kAvx512, KernelPath::kNeon}) {
    if (!kernels::kernel_path_supported(path)) continue;
    ASSERT_TRUE(kernels::set_kernel_path(path).ok());
    for (const auto& episode : kEpisodes) {
      std::vector<const uint8_t*> seen;
      for (int i : episode)
        seen.push_back(frames[static_cast<size_t>(i)].data());
      for (int t = 0; t < static_cast<int>(seen.size()); ++t) {
        const std::vector<const uint8_t*> stack = stack_at(seen, t, k);
        for (int p = 0; p < kFrameBytes; ++p)
          for (int c = 0; c < k; ++c)
            input[static_cast<size_t>(p) * k + c] = stack[static_cast<size_t>(c)][p];
        float want[4], got[4];
        w8a16_forward(s8->file, input.data(), want, k);
        ASSERT_TRUE(s8->net.forward(seen[static_cast<size_t>(t)], t == 0, got).ok());
        for (int a = 0; a < 4; ++a)  // conv1 in bands of rows: still exact sums, the same bits
          ASSERT_EQ(got[a], want[a]) << kernels::kernel_path_name(path) << " step " << t;
      }
    }
  }
  ASSERT_TRUE(kernels::set_kernel_path(kernels::default_kernel_path()).ok());
}

// The firmware's trained agent (tools/firmware/weights: 40 epochs on the 5x5 grid with --history
// 4, calibrated int8) against the f32 network of its own weights (scale * q), on the stacks of
// the teacher's route and of the exporter's random walk (tools/common/task_stacks.h).
TEST(InferenceNetwork, History4TrainedAgentsInt8FileTakesItsF32ActionsOnRouteAndRandomWalk) {
  const std::string source = __FILE__;
  const std::string path =
      source.substr(0, source.rfind("tests/models/")) + "tools/firmware/weights/q5x5_h4_int8.rlsw";
  std::FILE* in = std::fopen(path.c_str(), "rb");
  ASSERT_NE(in, nullptr) << path;
  std::vector<uint8_t> bytes(1 << 21);
  bytes.resize(std::fread(bytes.data(), 1, bytes.size(), in));
  std::fclose(in);
  auto s8 = bind_bytes(bytes);
  ASSERT_EQ(s8->net.history(), 4);
  std::vector<float> dequantised(Network::parameter_count(4, 4));
  for (int i = 0; i < kTensorCount; ++i) {
    const ParameterTensor t = Network::tensor(4, 4, i);
    const WeightTensor& view = s8->file.tensor(i);
    const size_t cols = t.count / static_cast<size_t>(t.shape[0]);
    for (size_t e = 0; e < t.count; ++e)
      dequantised[t.offset + e] = view.dtype == WeightDtype::kS8
                                      ? view.scales[e / cols] * static_cast<float>(view.s8()[e])
                                      : view.f32()[e];
  }
  auto f32 = bind_file(dequantised.data(), WeightDtype::kF32, 4);
  tools::TaskChoice grid;
  grid.grid = GridConfig::paper(5);
  tools::TaskWalk walk;
  ASSERT_TRUE(tools::walk_task_choice(grid, 100, tools::kRandomWalkSeed, &walk).ok());
  ASSERT_EQ(walk.route_steps, 7);
  int agree = 0;
  for (int s = 0; s < walk.steps(); ++s) {
    const uint8_t* frame = walk.frames.data() + static_cast<size_t>(s) * kFrameBytes;
    const bool start = walk.episode_start[static_cast<size_t>(s)] != 0;
    float q8[4], q32[4];
    ASSERT_TRUE(s8->net.forward(frame, start, q8).ok());
    ASSERT_TRUE(f32->net.forward(frame, start, q32).ok());
    agree += InferenceNetwork::greedy(q8, 4) == InferenceNetwork::greedy(q32, 4);
    for (int a = 0; a < 4; ++a)
      ASSERT_NEAR(q8[a], q32[a], 1e-3f) << s;  // the int16 activations' rounding only
  }
  EXPECT_EQ(agree, walk.steps());
}

TEST(InferenceNetwork, History4ArenaHoldsTheRingAndBadCallsAreRefused) {
  Reference ref(3, 4);
  const uint8_t frame[kFrameBytes] = {};
  for (WeightDtype dtype : {WeightDtype::kF32, WeightDtype::kS8}) {
    auto b = bind_file(ref.net.parameters(), dtype, 4);
    // K = 1's blocks and the ring of 4 x 7,056 B (inference_network.h); nothing else grows.
    EXPECT_EQ(b->plan.total_bytes(), dtype == WeightDtype::kF32 ? 100160u : 111296u);
    EXPECT_STREQ(b->plan.block(0).name, "q.history");
    EXPECT_EQ(b->arena.high_water(), b->plan.total_bytes());
    float q[4];
    // No history before an episode starts; one frame is not an input.
    EXPECT_EQ(b->net.forward(frame, false, q).code(), StatusCode::kFailedPrecondition);
    const Status one = b->net.forward(frame, q);
    EXPECT_EQ(one.code(), StatusCode::kFailedPrecondition);
    EXPECT_NE(std::strstr(one.message(), "sees 4 frames"), nullptr) << one.message();
    const uint8_t* stack[4] = {frame, frame, nullptr, frame};
    EXPECT_EQ(b->net.forward_stack(stack, q).code(), StatusCode::kInvalidArgument);
    EXPECT_EQ(b->net.forward(nullptr, true, q).code(), StatusCode::kInvalidArgument);
    const uint64_t before = heap_guard::allocation_count();
    ASSERT_TRUE(b->net.forward(frame, true, q).ok());
    for (int i = 0; i < 3; ++i)
      ASSERT_TRUE(b->net.forward(frame, false, q).ok());
    EXPECT_EQ(heap_guard::allocation_count(), before);
  }
  // A header whose history is not conv1.weight's depth.
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(models::build_rlsw(ref.net.parameters(), 4, 4, WeightDtype::kF32, &bytes).ok());
  weight_layout::store_u32(bytes.data() + weight_layout::kHistory, 2);
  weight_layout::store_u32(bytes.data() + weight_layout::kHeaderCrc,
                           crc32(bytes.data(), weight_layout::kHeaderCrc));
  WeightFile file;
  ASSERT_TRUE(WeightFile::open(bytes.data(), bytes.size(), &file).ok());
  EXPECT_STREQ(InferenceNetwork::check(file).message(),
               "weights: tensor 0 (conv1.weight) shape expected 32x8x8x2, found 32x8x8x4");
}

}  // namespace
}  // namespace rls::models
