// A training network that keeps each convolution's im2col from forward() for backward()'s filter
// gradients (NetworkConfig::keep_cols) against one that builds it again: the same outputs,
// gradients and, after a few SGD steps, parameters bit for bit, on 1 and 2 workers and at a batch
// below max_batch, without heap allocations; the plan holds one block per convolution, sized by the
// kernel's query, and only for a training network; forward_one() between forward() and backward()
// is refused as before.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "kernels/conv2d.h"
#include "kernels/kernel_path.h"
#include "models/network.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/heap_guard.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "runtime/thread_pool.h"

namespace rls::models {
namespace {

constexpr int kActions = 4;

struct FreeDeleter {
  void operator()(uint8_t* p) const { std::free(p); }
};

// A network bound exactly to its plan, with its own scratch.
struct Trained {
  explicit Trained(const NetworkConfig& config) {
    Network::plan(config, "q", plan);
    EXPECT_TRUE(plan.status().ok()) << plan.status().message();
    region.reset(
        static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
    arena = Arena(region.get(), plan.total_bytes());
    status = network.bind(config, "q", arena);
    scratch.resize(Network::scratch_bytes(config));
  }
  Status forward(const std::vector<const uint8_t*>& frames, float* q) {
    return network.forward(frames.data(), static_cast<int>(frames.size()), q, scratch.data(),
                           scratch.size());
  }
  Status backward(const float* grad_q) {
    return network.backward(grad_q, scratch.data(), scratch.size());
  }
  Plan plan;
  std::unique_ptr<uint8_t, FreeDeleter> region;
  Arena arena;
  Network network;
  Status status;
  std::vector<uint8_t> scratch;
};

const PlanBlock* find_block(const Plan& plan, const char* name) {
  for (int i = 0; i < plan.block_count(); ++i) {
    if (std::strcmp(plan.block(i).name, name) == 0) return &plan.block(i);
  }
  return nullptr;
}

kernels::Conv2dShape dqn_conv(int layer, int batch) {
  const int in_side[3] = {84, 20, 9}, in_c[3] = {1, 32, 64}, out_c[3] = {32, 64, 64};
  const int kernel[3] = {8, 4, 3}, stride[3] = {4, 2, 1};
  kernels::Conv2dShape s;
  s.batch = batch;
  s.in_h = s.in_w = in_side[layer];
  s.in_c = in_c[layer];
  s.out_c = out_c[layer];
  s.kernel_h = s.kernel_w = kernel[layer];
  s.stride = stride[layer];
  return s;
}

TEST(NetworkCols, PlanHoldsOneBlockPerConvolutionForTrainingNetworksOnly) {
  const char* const names[3] = {"q.conv1_cols", "q.conv2_cols", "q.conv3_cols"};
  for (int batch : {1, 7, 32}) {
    Trained keep(NetworkConfig{batch, kActions, true, true});
    Trained rebuild(NetworkConfig{batch, kActions, true, false});
    Trained inference(NetworkConfig{batch, kActions, false, true});
    ASSERT_TRUE(keep.status.ok()) << keep.status.message();
    ASSERT_TRUE(rebuild.status.ok());
    ASSERT_TRUE(inference.status.ok());
    size_t cols_bytes = 0;
    for (int layer = 0; layer < 3; ++layer) {
      const PlanBlock* block = find_block(keep.plan, names[layer]);
      ASSERT_NE(block, nullptr) << names[layer];
      EXPECT_EQ(block->bytes, kernels::f32_conv2d_cols_floats(dqn_conv(layer, batch)) * 4);
      cols_bytes += block->bytes;
      EXPECT_EQ(find_block(rebuild.plan, names[layer]), nullptr);
    }
    EXPECT_EQ(keep.plan.block_count(), rebuild.plan.block_count() + 3);
    EXPECT_EQ(keep.plan.total_bytes(), rebuild.plan.total_bytes() + cols_bytes);
    EXPECT_EQ(keep.arena.high_water(), keep.plan.total_bytes());
    EXPECT_EQ(find_block(inference.plan, names[0]), nullptr);  // keep_cols needs trainable
    // No chunk buffer for the passes that keep or read the columns.
    EXPECT_LE(Network::scratch_bytes(NetworkConfig{batch, kActions, true, true}),
              Network::scratch_bytes(NetworkConfig{batch, kActions, true, false}));
  }
}

// Three SGD steps on the same frames and output gradients, at batch 5 of max_batch 8.
TEST(NetworkCols, KeptIm2colGivesTheBitsOfRebuildingIt) {
  constexpr int kMaxBatch = 8;
  const size_t count = Network::parameter_count(kActions);
  for (int workers = 1; workers <= 2; ++workers) {
    SCOPED_TRACE(::testing::Message() << workers << " workers");
    ThreadPool pool;
    if (workers > 1) {
      ASSERT_TRUE(pool.start(workers).ok());
      kernels::set_parallel_runner(&pool);
    }
    Trained keep(NetworkConfig{kMaxBatch, kActions, true, true});
    Trained rebuild(NetworkConfig{kMaxBatch, kActions, true, false});
    ASSERT_TRUE(keep.status.ok() && rebuild.status.ok());
    Rng init(17, 1);
    keep.network.initialise(init);
    ASSERT_TRUE(rebuild.network.copy_parameters_from(keep.network).ok());
    Rng rng(3, 5);
    for (int step = 0; step < 3; ++step) {
      const int batch = step == 1 ? kMaxBatch : 5;
      std::vector<uint8_t> pixels(static_cast<size_t>(batch) * kFrameBytes);
      for (uint8_t& pixel : pixels)
        pixel = static_cast<uint8_t>(rng.next_u32() >> 24);
      std::vector<const uint8_t*> frames(batch);
      for (int b = 0; b < batch; ++b)
        frames[b] = pixels.data() + static_cast<size_t>(b) * kFrameBytes;
      std::vector<float> q_keep(batch * kActions), q_rebuild(batch * kActions);
      const uint64_t before = heap_guard::allocation_count();
      ASSERT_TRUE(keep.forward(frames, q_keep.data()).ok());
      EXPECT_EQ(heap_guard::allocation_count(), before) << "forward allocated";
      ASSERT_TRUE(rebuild.forward(frames, q_rebuild.data()).ok());
      EXPECT_EQ(std::memcmp(q_keep.data(), q_rebuild.data(), q_keep.size() * sizeof(float)), 0);
      std::vector<float> grad_q(batch * kActions);
      for (float& g : grad_q)
        g = rng.uniform_float(-1.0f, 1.0f);
      const uint64_t before_backward = heap_guard::allocation_count();
      ASSERT_TRUE(keep.backward(grad_q.data()).ok());
      EXPECT_EQ(heap_guard::allocation_count(), before_backward) << "backward allocated";
      ASSERT_TRUE(rebuild.backward(grad_q.data()).ok());
      ASSERT_EQ(
          std::memcmp(keep.network.gradients(), rebuild.network.gradients(), count * sizeof(float)),
          0)
          << "step " << step;
      for (Trained* t : {&keep, &rebuild}) {
        float* p = t->network.parameters();
        const float* g = t->network.gradients();
        for (size_t i = 0; i < count; ++i)
          p[i] -= 0.01f * g[i];
      }
    }
    EXPECT_EQ(
        std::memcmp(keep.network.parameters(), rebuild.network.parameters(), count * sizeof(float)),
        0);
    kernels::set_parallel_runner(nullptr);
  }
}

// forward_one() runs the plain passes at batch 1 and leaves nothing for backward(), as before.
TEST(NetworkCols, ForwardOneBetweenForwardAndBackwardIsRefused) {
  Trained keep(NetworkConfig{2, kActions, true, true});
  ASSERT_TRUE(keep.status.ok());
  Rng init(2, 1);
  keep.network.initialise(init);
  std::vector<uint8_t> pixels(2 * kFrameBytes, 100);
  const std::vector<const uint8_t*> frames = {pixels.data(), pixels.data() + kFrameBytes};
  float q[2 * kActions], q_one[kActions];
  const float grad_q[2 * kActions] = {1, 0, 0, 0, 0, 0, 0, 1};
  ASSERT_TRUE(keep.forward(frames, q).ok());
  ASSERT_TRUE(
      keep.network.forward_one(pixels.data(), q_one, keep.scratch.data(), keep.scratch.size())
          .ok());
  EXPECT_EQ(keep.backward(grad_q).code(), StatusCode::kFailedPrecondition);
  ASSERT_TRUE(keep.forward(frames, q).ok());
  EXPECT_TRUE(keep.backward(grad_q).ok());
}

}  // namespace
}  // namespace rls::models
