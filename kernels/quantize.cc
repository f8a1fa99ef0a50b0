#include "kernels/quantize.h"

#include <cmath>
#include <cstring>

namespace rls::kernels {

Status s8_quantize_rows(int rows, int cols, const float* w, int8_t* q, float* scales) {
  if (rows < 1 || cols < 1 || w == nullptr || q == nullptr || scales == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "s8_quantize_rows: rows %d, cols %d (both >= 1) and non-null pointers",
                         rows, cols);
  }
  for (int r = 0; r < rows; ++r) {
    const float* row = w + static_cast<size_t>(r) * cols;
    float max_abs = 0;
    for (int c = 0; c < cols; ++c) {
      if (!std::isfinite(row[c])) {
        return Status::Error(StatusCode::kInvalidArgument,
                             "s8_quantize_rows: row %d column %d is not finite", r, c);
      }
      max_abs = std::fmax(max_abs, std::fabs(row[c]));
    }
    // An all-zero row quantises to zeros under any scale; 1 keeps the scale valid (positive).
    const float scale = max_abs > 0 ? max_abs / 127.0f : 1.0f;
    scales[r] = scale;
    int8_t* out = q + static_cast<size_t>(r) * cols;
    for (int c = 0; c < cols; ++c) {
      // Divide (not multiply by 1/scale) so that the row's largest value lands on exactly +-127.
      float v = std::nearbyint(row[c] / scale);
      v = v > 127.0f ? 127.0f : (v < -127.0f ? -127.0f : v);
      out[c] = static_cast<int8_t>(v);
    }
  }
  return Status::Ok();
}

int s16_activation_max(int k) {
  if (k < 1) return 32767;
  const int64_t limit = ((int64_t{1} << 31) - 1) / (int64_t{127} * k);
  return limit < 32767 ? static_cast<int>(limit) : 32767;
}

Status s16_quantize_dynamic(int count, const float* y, int q_max, int16_t* q, float* scale) {
  if (count < 1 || q_max < 1 || q_max > 32767 || y == nullptr || q == nullptr || scale == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "s16_quantize_dynamic: count %d (>= 1), q_max %d (1..32767), non-null "
                         "pointers",
                         count, q_max);
  }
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

void s16_widen_u8(int count, const uint8_t* bytes, int16_t* q) {
  for (int i = 0; i < count; ++i)
    q[i] = static_cast<int16_t>(bytes[i]);
}

}  // namespace rls::kernels
