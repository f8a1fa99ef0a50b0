// int16 x int8 GEMV for the int16-activation layers, aarch64 NEON: four weight rows against one
// 8-value block of x, each int8 block widened to int16 (sxtl) and multiplied into four int32
// lanes with widening multiply-accumulates (smlal, smlal2), which wrap like the reference's sums.
// The dot-product extension (sdot) multiplies int8 by int8 only, so it has no use for int16
// activations.
#include <arm_neon.h>

#include "kernels/direct_s16_internal.h"

namespace rls::kernels::internal {
namespace {

inline int32x4_t mac8(int32x4_t acc, int16x8_t xv, const int8_t* w) {
  const int16x8_t wv = vmovl_s8(vld1_s8(w));
  acc = vmlal_s16(acc, vget_low_s16(xv), vget_low_s16(wv));
  return vmlal_high_s16(acc, xv, wv);
}

inline uint32_t finish(int32x4_t acc, int from, int k, const int16_t* x, const int8_t* w) {
  uint32_t s = static_cast<uint32_t>(vaddvq_s32(acc));
  for (int p = from; p < k; ++p)
    s += static_cast<uint32_t>(int32_t{x[p]} * int32_t{w[p]});
  return s;
}

}  // namespace

void s16s8_gemv_neon(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum) {
  const int full = k / 8 * 8;
  int r = 0;
  for (; r + 4 <= rows; r += 4) {
    const int8_t* w0 = w + static_cast<size_t>(r) * k;
    const int8_t* w1 = w0 + k;
    const int8_t* w2 = w1 + k;
    const int8_t* w3 = w2 + k;
    int32x4_t a0 = vdupq_n_s32(0), a1 = a0, a2 = a0, a3 = a0;
    for (int p = 0; p < full; p += 8) {
      const int16x8_t xv = vld1q_s16(x + p);
      a0 = mac8(a0, xv, w0 + p);
      a1 = mac8(a1, xv, w1 + p);
      a2 = mac8(a2, xv, w2 + p);
      a3 = mac8(a3, xv, w3 + p);
    }
    sum[r] = static_cast<int32_t>(finish(a0, full, k, x, w0));
    sum[r + 1] = static_cast<int32_t>(finish(a1, full, k, x, w1));
    sum[r + 2] = static_cast<int32_t>(finish(a2, full, k, x, w2));
    sum[r + 3] = static_cast<int32_t>(finish(a3, full, k, x, w3));
  }
  for (; r < rows; ++r) {
    const int8_t* wr = w + static_cast<size_t>(r) * k;
    int32x4_t a = vdupq_n_s32(0);
    for (int p = 0; p < full; p += 8)
      a = mac8(a, vld1q_s16(x + p), wr + p);
    sum[r] = static_cast<int32_t>(finish(a, full, k, x, wr));
  }
}

}  // namespace rls::kernels::internal
