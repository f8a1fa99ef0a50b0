// The int8 file's quantisation: the weights' (one portable loop, run by the writers) and the
// activations' argument checks and choice of path (kernel_table.h).
#include "kernels/quantize.h"

#include <cmath>

#include "kernels/kernel_table.h"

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
  return kernel_table().s16_quantize.fn(count, y, q_max, q, scale);
}

void s16_widen_u8(int count, const uint8_t* bytes, int16_t* q) {
  kernel_table().s16_widen_u8.fn(count, bytes, q);
}

}  // namespace rls::kernels
