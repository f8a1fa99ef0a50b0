#include "kernels/quantize.h"

#include <cmath>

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

Status u8_quantize_activations(size_t count, const float* x, uint8_t* q, float* scale) {
  if (count == 0 || x == nullptr || q == nullptr || scale == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "u8_quantize_activations: count %zu (>= 1) and non-null pointers", count);
  }
  float max_value = 0;
  for (size_t i = 0; i < count; ++i)
    max_value = x[i] > max_value ? x[i] : max_value;
  if (!(max_value > 0)) {
    *scale = 1.0f;
    for (size_t i = 0; i < count; ++i)
      q[i] = 0;
    return Status::Ok();
  }
  const float inverse = 255.0f / max_value;
  for (size_t i = 0; i < count; ++i) {
    // +0.5 and truncation rounds the non-negative values to nearest without a libm call per
    // element (this runs on every activation of every layer, on a Cortex-M too).
    float v = x[i] > 0 ? x[i] * inverse + 0.5f : 0.0f;
    v = v > 255.0f ? 255.0f : v;
    q[i] = static_cast<uint8_t>(v);
  }
  *scale = max_value / 255.0f;
  return Status::Ok();
}

}  // namespace rls::kernels
