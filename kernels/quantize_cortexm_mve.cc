// The int16 activations' quantisation (kernels/quantize.h) on Helium: the scalar code's
// arithmetic (quantize_scalar.cc), four floats or eight bytes an instruction. Exactly the same
// operations in the same order give the same bits: the maximum is taken on the bit patterns, and
// each value is |y| * inverse, + 0.5, truncated, clamped and given y's sign, one IEEE operation
// at a time (the build's -ffp-contract=off keeps the scalar code unfused too). MVE's
// floating-point arithmetic follows FPSCR as the scalar FPU's does (round to nearest, no flush
// to zero at reset).
#include <arm_mve.h>

#include <cstring>

#include "kernels/cortexm_mve_internal.h"
#include "kernels/quantize_internal.h"

namespace rls::kernels::internal {

Status s16_quantize_dynamic_cortexm_mve(int count, const float* y, int q_max, int16_t* q,
                                        float* scale) {
  const uint32x4_t magnitude = vdupq_n_u32(0x7FFFFFFFu);
  uint32x4_t m4 = vdupq_n_u32(0);
  int i = 0;
  for (; i + 4 <= count; i += 4)
    m4 = vmaxq_u32(m4, vandq_u32(vldrwq_u32(reinterpret_cast<const uint32_t*>(y + i)), magnitude));
  uint32_t m_bits = vmaxvq_u32(0, m4);
  for (; i < count; ++i) {
    uint32_t bits;
    std::memcpy(&bits, &y[i], sizeof(bits));
    bits &= 0x7FFFFFFFu;
    m_bits = bits > m_bits ? bits : m_bits;
  }
  // A non-finite value (the error and its message) or an all-zero tensor: the scalar code.
  if (m_bits >= 0x7F800000u || m_bits == 0) {
    return s16_quantize_dynamic_scalar(count, y, q_max, q, scale);
  }
  float m;
  std::memcpy(&m, &m_bits, sizeof(m));
  const float limit = static_cast<float>(q_max);
  *scale = m / limit;
  const float inverse = limit / m;
  const int32x4_t top = vdupq_n_s32(q_max);
  i = 0;
  for (; i + 4 <= count; i += 4) {
    const float32x4_t v = vldrwq_f32(y + i);
    // VCVT to integer truncates, as the scalar code's conversion of a non-negative value does.
    int32x4_t n = vcvtq_s32_f32(vaddq_n_f32(vmulq_n_f32(vabsq_f32(v), inverse), 0.5f));
    n = vminq_s32(n, top);
    n = vnegq_m_s32(n, n, vcmpltq_n_f32(v, 0.0f));
    vstrhq_s32(q + i, n);
  }
  for (; i < count; ++i) {
    int32_t v = static_cast<int32_t>(__builtin_fabsf(y[i]) * inverse + 0.5f);
    v = v < q_max ? v : q_max;
    q[i] = static_cast<int16_t>(y[i] < 0 ? -v : v);
  }
  return Status::Ok();
}

void s16_widen_u8_cortexm_mve(int count, const uint8_t* bytes, int16_t* q) {
  int i = 0;
  for (; i + 8 <= count; i += 8)
    vstrhq_u16(reinterpret_cast<uint16_t*>(q + i), vldrbq_u16(bytes + i));
  for (; i < count; ++i)
    q[i] = static_cast<int16_t>(bytes[i]);
}

}  // namespace rls::kernels::internal
