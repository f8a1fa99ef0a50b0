// What the InferenceNetwork tests share: a training-layout network to compare with, a file built
// from its parameters and bound to an arena of exactly its plan, the grid's frames, and the int8
// runtime's function written out independently of kernels/
// (tests/models/inference_network_test.cc).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "env/grid_nav.h"
#include "models/export/rlsw_writer.h"
#include "models/inference_network.h"
#include "models/network.h"
#include "runtime/rng.h"

namespace rls::models::inference_test {

// A training-layout network (inference config) with the reference initialisation.
struct Reference {
  Plan plan;
  std::vector<uint8_t> region;
  Arena arena;
  Network net;
  std::vector<uint8_t> scratch;
  explicit Reference(uint64_t seed, int history = 1) {
    NetworkConfig config;
    config.max_batch = 1;
    config.trainable = false;
    config.history = history;
    Network::plan(config, "ref", plan);
    region.resize(plan.total_bytes() + 64);
    void* base = region.data() + (64 - reinterpret_cast<uintptr_t>(region.data()) % 64) % 64;
    arena = Arena(base, plan.total_bytes());
    EXPECT_TRUE(net.bind(config, "ref", arena).ok());
    Rng rng(seed, 1);
    net.initialise(rng);
    scratch.resize(Network::scratch_bytes(config) + 64);
  }
  void* aligned_scratch() {
    return scratch.data() + (64 - reinterpret_cast<uintptr_t>(scratch.data()) % 64) % 64;
  }
  void forward(const uint8_t* frame, float* q) { forward_stack(&frame, q); }
  // frames: the K frames of one input, oldest first.
  void forward_stack(const uint8_t* const* frames, float* q) {
    ASSERT_TRUE(net.forward(frames, 1, q, aligned_scratch(), scratch.size() - 64).ok());
  }
  void forward_one(const uint8_t* const* frames, float* q) {
    ASSERT_TRUE(net.forward_one(frames, q, aligned_scratch(), scratch.size() - 64).ok());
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

inline std::unique_ptr<Bound> bind_bytes(std::vector<uint8_t> bytes) {
  auto b = std::make_unique<Bound>();
  b->bytes = std::move(bytes);
  EXPECT_TRUE(WeightFile::open(b->bytes.data(), b->bytes.size(), &b->file).ok());
  InferenceNetwork::plan(b->file, "q", b->plan);
  EXPECT_TRUE(b->plan.status().ok());
  b->region.resize(b->plan.total_bytes() + 64);
  void* base = b->region.data() + (64 - reinterpret_cast<uintptr_t>(b->region.data()) % 64) % 64;
  b->arena = Arena(base, b->plan.total_bytes());
  EXPECT_TRUE(b->net.bind(b->file, "q", b->arena).ok());
  return b;
}

inline std::unique_ptr<Bound> bind_file(const float* parameters, WeightDtype dtype,
                                        int history = 1) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(models::build_rlsw(parameters, 4, history, dtype, &bytes).ok());
  return bind_bytes(std::move(bytes));
}

inline std::vector<std::vector<uint8_t>> grid_frames(int size) {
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

// The int8 runtime's function as docs/FORMAT.md states it, written out here with plain loops and
// int64 sums (independent of kernels/): int16 activations quantised per tensor on each frame,
// exact integer sums, the f32 epilogue.
struct W8A16Layer {
  int in_side, in_c, out_c, kernel, stride;  // a dense layer: in_side 1, kernel 1
};
constexpr W8A16Layer kW8A16Layers[5] = {{84, 0, 32, 8, 4},  // in_c: the history
                                        {20, 32, 64, 4, 2},
                                        {9, 64, 64, 3, 1},
                                        {1, 3136, 512, 1, 1},
                                        {1, 512, 4, 1, 1}};

// input: the K frames interleaved, pixel by pixel (conv1's NHWC input with C = K).
inline void w8a16_forward(const WeightFile& file, const uint8_t* input, float* q_out,
                          int history = 1) {
  std::vector<int32_t> x(input, input + kFrameBytes * history);
  float x_scale = 1.0f / 255.0f;
  for (int l = 0; l < 5; ++l) {
    W8A16Layer L = kW8A16Layers[l];
    if (l == 0) L.in_c = history;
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

}  // namespace rls::models::inference_test
