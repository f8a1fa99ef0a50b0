// The int16 activations' quantisation (kernels/quantize.h) as plain loops: the code of the
// table's s16_quantize and s16_widen_u8 entries on every path.
#include <cmath>
#include <cstring>

#include "kernels/quantize_internal.h"

namespace rls::kernels::internal {

Status s16_quantize_dynamic_scalar(int count, const float* y, int q_max, int16_t* q, float* scale) {
  // max |y| on the bit patterns: for non-negative IEEE floats the integer order is the numeric
  // order, and every infinity or NaN lies at or above 0x7F800000, so one integer maximum per value
  // finds both the scale and any non-finite value (no float compare and branch per value).
  uint32_t m_bits = 0;
#pragma GCC unroll 4
  for (int i = 0; i < count; ++i) {
    uint32_t bits;
    std::memcpy(&bits, &y[i], sizeof(bits));
    bits &= 0x7FFFFFFFu;
    m_bits = bits > m_bits ? bits : m_bits;
  }
  if (m_bits >= 0x7F800000u) {
    for (int i = 0; i < count; ++i) {
      if (!std::isfinite(y[i])) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "s16_quantize_dynamic: value %d is not finite", i);
      }
    }
  }
  float m;
  std::memcpy(&m, &m_bits, sizeof(m));
  if (m == 0) {
    *scale = 1.0f;
    for (int i = 0; i < count; ++i)
      q[i] = 0;
    return Status::Ok();
  }
  const float limit = static_cast<float>(q_max);
  *scale = m / limit;
  const float inverse = limit / m;
#pragma GCC unroll 4
  for (int i = 0; i < count; ++i) {
    // |y| * inverse <= q_max (to a rounding), so the conversion is in range.
    int32_t v = static_cast<int32_t>(std::fabs(y[i]) * inverse + 0.5f);
    v = v < q_max ? v : q_max;
    q[i] = static_cast<int16_t>(y[i] < 0 ? -v : v);
  }
  return Status::Ok();
}

void s16_widen_u8_scalar(int count, const uint8_t* bytes, int16_t* q) {
  for (int i = 0; i < count; ++i)
    q[i] = static_cast<int16_t>(bytes[i]);
}

}  // namespace rls::kernels::internal
