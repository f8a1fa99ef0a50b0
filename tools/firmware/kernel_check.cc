#include "tools/firmware/kernel_check.h"

#include <cstring>

#include "kernels/direct_s16.h"
#include "kernels/kernel_path.h"
#include "kernels/quantize.h"

namespace rls::firmware {
namespace {

struct Lcg {
  uint32_t state;
  uint32_t next() { return state = state * 1664525u + 1013904223u; }
  int range(int lo, int hi) { return lo + static_cast<int>((next() >> 8) % (hi - lo + 1)); }
};

constexpr size_t kInput = 4096;    // int16 values
constexpr size_t kWeights = 8192;  // int8 values
constexpr size_t kOutput = 4096;   // floats, twice (DSP and reference)
constexpr size_t kScratch = 8192;  // bytes

bool same(const float* a, const float* b, size_t n) {
  return std::memcmp(a, b, n * sizeof(float)) == 0;
}

// The activations' quantisation and the frame's widening on the active path against the scalar
// path's, on ragged lengths (not multiples of 4 or 8) with the values that test the rounding's
// edges: signed zeros, the largest value of either sign, halves, an all-zero tensor (the scalar
// code's special case) and a NaN (both must refuse it).
void check_quantize(uint8_t* memory, KernelCheck* result, Lcg* rng) {
  float* y = reinterpret_cast<float*>(memory);
  int16_t* got = reinterpret_cast<int16_t*>(y + kOutput);
  int16_t* want = got + kOutput;
  const uint8_t* bytes = reinterpret_cast<const uint8_t*>(want + kOutput);
  for (int c = 0; c < 30; ++c) {
    const int count = c < 3 ? c + 1 : rng->range(1, static_cast<int>(kOutput));
    const int q_max = c % 4 == 0 ? 32767 : rng->range(1, 32767);
    const float unit = 1e-3f * static_cast<float>(rng->range(1, 1000));
    for (int i = 0; i < count; ++i) {
      const int k = rng->range(-2000, 2000);
      y[i] = i % 7 == 3 ? -0.0f
                        : (i % 5 == 1 ? (static_cast<float>(k) + 0.5f) * unit
                                      : static_cast<float>(k) * unit / 7.0f);
    }
    if (c == 5) {
      for (int i = 0; i < count; ++i)
        y[i] = i % 2 == 0 ? 0.0f : -0.0f;
    }
    if (c == 6) y[count / 2] = __builtin_nanf("");
    if (c % 3 == 1) y[count - 1] = -1.5f * unit * 2000.0f;
    float got_scale = 0, want_scale = 0;
    const Status got_status = kernels::s16_quantize_dynamic(count, y, q_max, got, &got_scale);
    Status want_status;
    {
      const kernels::PathScope scalar(kernels::KernelPath::kScalar);
      want_status = kernels::s16_quantize_dynamic(count, y, q_max, want, &want_scale);
    }
    ++result->cases;
    const bool same_status = got_status.ok() == want_status.ok();
    const bool same_values =
        !want_status.ok() ||
        (std::memcmp(got, want, static_cast<size_t>(count) * sizeof(int16_t)) == 0 &&
         std::memcmp(&got_scale, &want_scale, sizeof(float)) == 0);
    if (!same_status || !same_values) {
      ++result->mismatches;
      if (result->first_bad < 0) result->first_bad = 100 + c;
    }
  }
  for (int c = 0; c < 10; ++c) {
    const int count = rng->range(1, static_cast<int>(kOutput));
    kernels::s16_widen_u8(count, bytes, got);
    {
      const kernels::PathScope scalar(kernels::KernelPath::kScalar);
      kernels::s16_widen_u8(count, bytes, want);
    }
    ++result->cases;
    if (std::memcmp(got, want, static_cast<size_t>(count) * sizeof(int16_t)) != 0) {
      ++result->mismatches;
      if (result->first_bad < 0) result->first_bad = 200 + c;
    }
  }
}

// The check's buffers, carved from the caller's memory.
struct CheckBuffers {
  int16_t* input;  // +1 element for an unaligned view
  int8_t* weights;
  float* got;
  float* want;
  uint8_t* scratch;
  float* scales;
  float* bias;
};

constexpr size_t kCheckBytes =
    2 * kInput + 16 + kWeights + 2 * 4 * kOutput + kScratch + 2 * 4 * 256;

CheckBuffers carve_buffers(uint8_t* memory) {
  CheckBuffers b;
  b.input = reinterpret_cast<int16_t*>(memory);
  b.weights = reinterpret_cast<int8_t*>(memory + 2 * kInput + 16);
  b.got = reinterpret_cast<float*>(memory + 2 * kInput + 16 + kWeights);
  b.want = b.got + kOutput;
  b.scratch = reinterpret_cast<uint8_t*>(b.want + kOutput);
  b.scales = reinterpret_cast<float*>(b.scratch + kScratch);
  b.bias = b.scales + 256;
  return b;
}

// 60 random ragged shapes, convolutions and (every fifth) dense layers.
void check_random_shapes(const CheckBuffers& b, Lcg* rng, KernelCheck* result) {
  for (int c = 0; c < 60; ++c) {
    kernels::Conv2dShape s;
    s.batch = 1;
    s.kernel_h = s.kernel_w = rng->range(1, 4);
    s.stride = rng->range(1, 3);
    s.in_c = c % 3 == 0 ? rng->range(1, 5) : 4 * rng->range(1, 6) / (c % 4 == 1 ? 2 : 1);
    s.in_h = s.kernel_h + rng->range(0, 6);
    s.in_w = s.kernel_w + rng->range(0, 6);
    s.out_c = rng->range(1, 11);
    s.pad = 0;
    if (c % 10 == 3) {
      // A patch of at most 4: the MVE convolution's scratch cannot hold three gathered patches
      // and it reads the image by kernel rows instead.
      s.kernel_h = s.kernel_w = 1;
      s.in_c = 1 + c % 4;
    }
    const bool dense = c % 5 == 4;
    const size_t in_count = static_cast<size_t>(s.in_h) * s.in_w * s.in_c + 1;
    const int in = rng->range(1, 300), out = rng->range(1, 13);
    const size_t w_count =
        dense ? static_cast<size_t>(in) * out : static_cast<size_t>(s.out_c) * s.patch();
    const size_t out_count =
        dense ? static_cast<size_t>(out) : static_cast<size_t>(s.out_h()) * s.out_w() * s.out_c;
    if (in_count > kInput || w_count > kWeights || out_count > kOutput) continue;
    const int q_max = kernels::s16_activation_max(dense ? in : s.patch());
    for (size_t i = 0; i < kInput; ++i)
      b.input[i] = static_cast<int16_t>(rng->range(-q_max, q_max));
    for (size_t i = 0; i < w_count; ++i)
      b.weights[i] = static_cast<int8_t>(rng->range(-127, 127));
    for (int i = 0; i < 256; ++i) {
      b.scales[i] = 1e-4f * static_cast<float>(rng->range(1, 100));
      b.bias[i] = 1e-2f * static_cast<float>(rng->range(-100, 100));
    }
    const bool relu = c % 2 == 0;
    // Every seventh case reads the input one element in, so not word aligned: the DSP path must
    // see that and fall back.
    const int16_t* x = b.input + (c % 7 == 6 ? 1 : 0);
    Status status;
    if (dense) {
      status = kernels::s16_dense_direct(1, in, out, x, 0.01f, b.weights, b.scales, b.bias, relu,
                                         b.got, b.scratch, kScratch);
      kernels::s16_dense_direct_reference(1, in, out, x, 0.01f, b.weights, b.scales, b.bias, relu,
                                          b.want);
    } else {
      // Half the cases get only the scratch the network plans (the least the dispatcher takes),
      // which sends the MVE code's smallest patches down its by-rows tile.
      const size_t scratch_bytes =
          c % 2 == 1 ? kernels::s16_conv2d_direct_scratch_bytes(s) : kScratch;
      status = kernels::s16_conv2d_direct(s, x, 0.01f, b.weights, b.scales, b.bias, relu, b.got,
                                          b.scratch, scratch_bytes);
      kernels::s16_conv2d_direct_reference(s, x, 0.01f, b.weights, b.scales, b.bias, relu, b.want);
    }
    ++result->cases;
    if (!status.ok() || !same(b.got, b.want, out_count)) {
      ++result->mismatches;
      if (result->first_bad < 0) result->first_bad = c;
    }
  }
}

// The DQN's kernel rows, which the shapes above never reach: runs of 128 (conv2: 4 x 32
// channels) and 192 (conv3: 3 x 64) values, the DSP code's two rows unrolled whole. Each shape
// runs twice, without ReLU in more scratch than planned and with ReLU in the planned scratch;
// the last three end on a ragged group of channels (pixel by pixel there). Their own generator,
// so the cases above and the quantisation's keep their values.
void check_dqn_rows(const CheckBuffers& b, KernelCheck* result) {
  struct RowCase {
    int kernel_h, kernel_w, in_c, in_h, in_w, stride, out_c;
  };
  constexpr RowCase kRowCases[] = {
      {5, 1, 192, 6, 2, 1, 8},  // run 192, patch 960: 2x2 pixels, two full groups
      {4, 4, 32, 5, 6, 1, 6},   // run 128, patch 512: 2x3 pixels
      {2, 2, 64, 4, 5, 2, 9},   // run 128, patch 256: 2x2 pixels
      {3, 3, 64, 5, 5, 1, 7},   // run 192, patch 576: 3x3 pixels
  };
  Lcg rows_rng{271828u};
  for (int r = 0; r < static_cast<int>(sizeof(kRowCases) / sizeof(kRowCases[0])); ++r) {
    const RowCase& row = kRowCases[r];
    kernels::Conv2dShape s;
    s.batch = 1;
    s.kernel_h = row.kernel_h;
    s.kernel_w = row.kernel_w;
    s.in_c = row.in_c;
    s.in_h = row.in_h;
    s.in_w = row.in_w;
    s.stride = row.stride;
    s.out_c = row.out_c;
    s.pad = 0;
    const size_t w_count = static_cast<size_t>(s.out_c) * s.patch();
    const size_t out_count = static_cast<size_t>(s.out_h()) * s.out_w() * s.out_c;
    const size_t in_count = static_cast<size_t>(s.in_h) * s.in_w * s.in_c;
    if (in_count > kInput || w_count > kWeights || out_count > kOutput ||
        8 * static_cast<size_t>(s.patch()) > kScratch) {
      ++result->cases;  // a case the buffers cannot hold fails rather than being left out
      ++result->mismatches;
      if (result->first_bad < 0) result->first_bad = 60 + 2 * r;
      continue;
    }
    const int q_max = kernels::s16_activation_max(s.patch());
    for (size_t i = 0; i < in_count; ++i)
      b.input[i] = static_cast<int16_t>(rows_rng.range(-q_max, q_max));
    for (size_t i = 0; i < w_count; ++i)
      b.weights[i] = static_cast<int8_t>(rows_rng.range(-127, 127));
    for (int i = 0; i < s.out_c; ++i) {
      b.scales[i] = 1e-4f * static_cast<float>(rows_rng.range(1, 100));
      b.bias[i] = 1e-2f * static_cast<float>(rows_rng.range(-100, 100));
    }
    for (int relu = 0; relu < 2; ++relu) {
      const size_t scratch_bytes = relu ? kernels::s16_conv2d_direct_scratch_bytes(s) : kScratch;
      const Status status =
          kernels::s16_conv2d_direct(s, b.input, 0.01f, b.weights, b.scales, b.bias, relu != 0,
                                     b.got, b.scratch, scratch_bytes);
      kernels::s16_conv2d_direct_reference(s, b.input, 0.01f, b.weights, b.scales, b.bias,
                                           relu != 0, b.want);
      ++result->cases;
      if (!status.ok() || !same(b.got, b.want, out_count)) {
        ++result->mismatches;
        if (result->first_bad < 0) result->first_bad = 60 + 2 * r + relu;
      }
    }
  }
}

}  // namespace

KernelCheck check_cortexm_kernels(kernels::KernelPath path, uint8_t* memory, size_t bytes) {
  KernelCheck result;
  const kernels::PathScope scope(path);
  if (!scope.status().ok() || bytes < kCheckBytes) {
    result.mismatches = 1;
    return result;
  }
  const CheckBuffers buffers = carve_buffers(memory);
  Lcg rng{12345u};
  check_random_shapes(buffers, &rng, &result);
  check_dqn_rows(buffers, &result);
  // The quantisation has its own code only on the MVE path.
  if (path == kernels::KernelPath::kCortexMMve) check_quantize(memory, &result, &rng);
  return result;
}

}  // namespace rls::firmware
