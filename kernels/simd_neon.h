// The NEON vector type of the shape-generic loops: 4 float lanes, the members of simd_avx2.h's
// VecAvx2 (see there). NEON has no masked loads, so partial operations go lane by lane through
// a staging vector: they only run on the last few elements of a row.
// Include only from files built for aarch64: the type has internal linkage.
#pragma once

#include <arm_neon.h>

#include <cstddef>
#include <cstdint>

namespace rls::kernels::internal {
namespace {

struct VecNeon {
  using Reg = float32x4_t;
  static constexpr int kLanes = 4;
  static constexpr const char* kName = "neon";

  static Reg zero() { return vdupq_n_f32(0.0f); }
  static Reg set1(float x) { return vdupq_n_f32(x); }
  static Reg load(const float* p) { return vld1q_f32(p); }
  static void store(float* p, Reg v) { vst1q_f32(p, v); }
  static Reg load_partial(const float* p, int n) {
    float tmp[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    for (int i = 0; i < n; ++i)
      tmp[i] = p[i];
    return vld1q_f32(tmp);
  }
  static void store_partial(float* p, Reg v, int n) {
    float tmp[4];
    vst1q_f32(tmp, v);
    for (int i = 0; i < n; ++i)
      p[i] = tmp[i];
  }
  static Reg from_u8(const uint8_t* p) {
    uint8_t tmp[8] = {p[0], p[1], p[2], p[3], 0, 0, 0, 0};
    const uint16x4_t wide = vget_low_u16(vmovl_u8(vld1_u8(tmp)));
    return vcvtq_f32_u32(vmovl_u16(wide));
  }
  static Reg from_u8_partial(const uint8_t* p, int n) {
    uint8_t tmp[4] = {0, 0, 0, 0};
    for (int i = 0; i < n; ++i)
      tmp[i] = p[i];
    return from_u8(tmp);
  }
  static void prefetch(const float* p) { __builtin_prefetch(p); }

  static Reg add(Reg a, Reg b) { return vaddq_f32(a, b); }
  static Reg sub(Reg a, Reg b) { return vsubq_f32(a, b); }
  static Reg mul(Reg a, Reg b) { return vmulq_f32(a, b); }
  static Reg div(Reg a, Reg b) { return vdivq_f32(a, b); }
  static Reg sqrt(Reg a) { return vsqrtq_f32(a); }
  static Reg fma(Reg a, Reg b, Reg c) { return vfmaq_f32(c, a, b); }
  // vmaxnmq would return the number for a NaN operand; the compare-and-select gives 0, as the
  // references do.
  static Reg relu(Reg v) { return keep_where_positive(v, v); }
  static Reg keep_where_positive(Reg m, Reg v) {
    const uint32x4_t keep = vcgtq_f32(m, vdupq_n_f32(0.0f));
    return vreinterpretq_f32_u32(vandq_u32(vreinterpretq_u32_f32(v), keep));
  }
  static float reduce_add(Reg v) {
    // (0+2, 1+3), then the pair: the order VecAvx2 uses on its last four lanes.
    const float32x2_t s = vadd_f32(vget_low_f32(v), vget_high_f32(v));
    return vget_lane_f32(s, 0) + vget_lane_f32(s, 1);
  }

  // Members gemm_small_loops.h added.
  // Lane i = the sum of the lanes of v[i], for v[0 .. kLanes): two rounds of pairwise adds.
  static Reg reduce_add_each(const Reg* v) {
    return vpaddq_f32(vpaddq_f32(v[0], v[1]), vpaddq_f32(v[2], v[3]));
  }
};

}  // namespace
}  // namespace rls::kernels::internal
