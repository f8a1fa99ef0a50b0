// aarch64: NEON is baseline, no extra flags. Twelve chains of 4-lane FMAs (32 vector registers
// leave plenty of room).
#include <arm_neon.h>

#include "tools/bench/fma_peak.h"

namespace rls::tools::bench {

uint64_t fma_loop_neon(int64_t iterations, float* sink) {
  const float32x4_t x = vdupq_n_f32(0.999999f);
  const float32x4_t y = vdupq_n_f32(1e-7f);
  float32x4_t a[kFmaChains];
  for (int c = 0; c < kFmaChains; ++c)
    a[c] = vdupq_n_f32(1.0f + 0.1f * static_cast<float>(c));
  for (int64_t i = 0; i < iterations; ++i) {
    for (int c = 0; c < kFmaChains; ++c)
      a[c] = vfmaq_f32(y, a[c], x);
  }
  float32x4_t sum = a[0];
  for (int c = 1; c < kFmaChains; ++c)
    sum = vaddq_f32(sum, a[c]);
  *sink = vgetq_lane_f32(sum, 0) + vgetq_lane_f32(sum, 3);
  return static_cast<uint64_t>(iterations) * kFmaChains * 4 * 2;
}

}  // namespace rls::tools::bench
