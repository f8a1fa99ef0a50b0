// The reference matrix-vector product: each row summed in k order, then the bias and the ReLU.
#include <cstddef>

#include "kernels/gemv_internal.h"

namespace rls::kernels::internal {

void f32_gemv_rows_scalar(int row_begin, int row_end, int k, int ldw, const float* w,
                          const float* x, const float* bias, bool relu, float* y) {
  for (int j = row_begin; j < row_end; ++j) {
    const float* row = w + static_cast<ptrdiff_t>(j) * ldw;
    float sum = 0.0f;
    for (int p = 0; p < k; ++p)
      sum += row[p] * x[p];
    if (bias != nullptr) sum += bias[j];
    y[j] = relu && !(sum > 0.0f) ? 0.0f : sum;
  }
}

}  // namespace rls::kernels::internal
