// int16 x int8 GEMV for the int16-activation layers, aarch64 NEON: the step of direct_s16_loops.h
// over one 8-value block of x, each int8 block widened to int16 (sxtl) and multiplied into four
// int32 lanes with widening multiply-accumulates (smlal, smlal2), which wrap like the reference's
// sums. The dot-product extension (sdot) multiplies int8 by int8 only, so it has no use for int16
// activations. The ragged end of k is left to the plain loop.
#include <arm_neon.h>

#include "kernels/direct_s16_internal.h"
#include "kernels/direct_s16_loops.h"

namespace rls::kernels::internal {
namespace {

struct NeonStep : S16s8PlainTail<NeonStep> {
  using Acc = int32x4_t;
  using X = int16x8_t;
  static constexpr int kBlock = 8;

  using S16s8PlainTail::S16s8PlainTail;

  static Acc zero() { return vdupq_n_s32(0); }
  static X load_x(const int16_t* x) { return vld1q_s16(x); }
  static Acc mac(Acc acc, X xv, const int8_t* w) {
    const int16x8_t wv = vmovl_s8(vld1_s8(w));
    acc = vmlal_s16(acc, vget_low_s16(xv), vget_low_s16(wv));
    return vmlal_high_s16(acc, xv, wv);
  }
  static uint32_t reduce(Acc acc, const int8_t*) { return static_cast<uint32_t>(vaddvq_s32(acc)); }
};

}  // namespace

void s16s8_gemv_neon(int rows, int k, const int16_t* x, const int8_t* w, int32_t* sum) {
  s16s8_gemv_loops<NeonStep>(rows, k, x, w, sum);
}

}  // namespace rls::kernels::internal
