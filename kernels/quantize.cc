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

}  // namespace rls::kernels
