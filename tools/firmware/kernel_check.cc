#include "tools/firmware/kernel_check.h"

#include <cstring>

#include "kernels/direct_s16.h"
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

}  // namespace

KernelCheck check_dsp_kernels(uint8_t* memory, size_t bytes) {
  KernelCheck result;
  const size_t need = 2 * kInput + 16 + kWeights + 2 * 4 * kOutput + kScratch + 2 * 4 * 256;
  if (bytes < need) {
    result.mismatches = 1;
    return result;
  }
  int16_t* input = reinterpret_cast<int16_t*>(memory);  // +1 element for an unaligned view
  int8_t* weights = reinterpret_cast<int8_t*>(memory + 2 * kInput + 16);
  float* got = reinterpret_cast<float*>(memory + 2 * kInput + 16 + kWeights);
  float* want = got + kOutput;
  uint8_t* scratch = reinterpret_cast<uint8_t*>(want + kOutput);
  float* scales = reinterpret_cast<float*>(scratch + kScratch);
  float* bias = scales + 256;
  Lcg rng{12345u};
  for (int c = 0; c < 60; ++c) {
    kernels::Conv2dShape s;
    s.batch = 1;
    s.kernel_h = s.kernel_w = rng.range(1, 4);
    s.stride = rng.range(1, 3);
    s.in_c = c % 3 == 0 ? rng.range(1, 5) : 4 * rng.range(1, 6) / (c % 4 == 1 ? 2 : 1);
    s.in_h = s.kernel_h + rng.range(0, 6);
    s.in_w = s.kernel_w + rng.range(0, 6);
    s.out_c = rng.range(1, 11);
    s.pad = 0;
    const bool dense = c % 5 == 4;
    const size_t in_count = static_cast<size_t>(s.in_h) * s.in_w * s.in_c + 1;
    const int in = rng.range(1, 300), out = rng.range(1, 13);
    const size_t w_count =
        dense ? static_cast<size_t>(in) * out : static_cast<size_t>(s.out_c) * s.patch();
    const size_t out_count =
        dense ? static_cast<size_t>(out) : static_cast<size_t>(s.out_h()) * s.out_w() * s.out_c;
    if (in_count > kInput || w_count > kWeights || out_count > kOutput) continue;
    const int q_max = kernels::s16_activation_max(dense ? in : s.patch());
    for (size_t i = 0; i < kInput; ++i)
      input[i] = static_cast<int16_t>(rng.range(-q_max, q_max));
    for (size_t i = 0; i < w_count; ++i)
      weights[i] = static_cast<int8_t>(rng.range(-127, 127));
    for (int i = 0; i < 256; ++i) {
      scales[i] = 1e-4f * static_cast<float>(rng.range(1, 100));
      bias[i] = 1e-2f * static_cast<float>(rng.range(-100, 100));
    }
    const bool relu = c % 2 == 0;
    // Every seventh case reads the input one element in, so not word aligned: the DSP path must
    // see that and fall back.
    const int16_t* x = input + (c % 7 == 6 ? 1 : 0);
    Status status;
    if (dense) {
      status = kernels::s16_dense_direct(1, in, out, x, 0.01f, weights, scales, bias, relu, got,
                                         scratch, kScratch);
      kernels::s16_dense_direct_reference(1, in, out, x, 0.01f, weights, scales, bias, relu, want);
    } else {
      status = kernels::s16_conv2d_direct(s, x, 0.01f, weights, scales, bias, relu, got, scratch,
                                          kScratch);
      kernels::s16_conv2d_direct_reference(s, x, 0.01f, weights, scales, bias, relu, want);
    }
    ++result.cases;
    if (!status.ok() || !same(got, want, out_count)) {
      ++result.mismatches;
      if (result.first_bad < 0) result.first_bad = c;
    }
  }
  return result;
}

}  // namespace rls::firmware
