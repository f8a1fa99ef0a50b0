// Memory-bound loops written so the compiler vectorises them; none is worth an ISA file of its
// own next to the GEMMs (together they are well under 1% of a training step).
#include "kernels/elementwise.h"

#include <cmath>
#include <cstddef>

namespace rls::kernels {
namespace {

Status bad_matrix(const char* what, int rows, int cols) {
  return Status::Error(StatusCode::kInvalidArgument, "%s: sizes must be positive (rows=%d cols=%d)",
                       what, rows, cols);
}

Status null_pointer(const char* what, const char* name) {
  return Status::Error(StatusCode::kInvalidArgument, "%s: %s is null", what, name);
}

}  // namespace

Status f32_from_u8(size_t count, const uint8_t* in, float scale, float* out) {
  if (count == 0) return Status::Ok();
  if (in == nullptr) return null_pointer("f32_from_u8", "in");
  if (out == nullptr) return null_pointer("f32_from_u8", "out");
  for (size_t i = 0; i < count; ++i)
    out[i] = static_cast<float>(in[i]) * scale;
  return Status::Ok();
}

Status f32_bias_relu(int rows, int cols, const float* bias, bool relu, float* data) {
  if (rows <= 0 || cols <= 0) return bad_matrix("f32_bias_relu", rows, cols);
  if (data == nullptr) return null_pointer("f32_bias_relu", "data");
  for (int r = 0; r < rows; ++r) {
    float* row = data + static_cast<ptrdiff_t>(r) * cols;
    if (bias != nullptr) {
      for (int c = 0; c < cols; ++c)
        row[c] += bias[c];
    }
    if (relu) {
      for (int c = 0; c < cols; ++c)
        row[c] = row[c] > 0.0f ? row[c] : 0.0f;
    }
  }
  return Status::Ok();
}

Status f32_relu_backward(size_t count, const float* output, float* grad) {
  if (count == 0) return Status::Ok();
  if (output == nullptr) return null_pointer("f32_relu_backward", "output");
  if (grad == nullptr) return null_pointer("f32_relu_backward", "grad");
  for (size_t i = 0; i < count; ++i)
    grad[i] = output[i] > 0.0f ? grad[i] : 0.0f;
  return Status::Ok();
}

Status f32_column_sum(int rows, int cols, const float* grad, float* grad_bias) {
  if (rows <= 0 || cols <= 0) return bad_matrix("f32_column_sum", rows, cols);
  if (grad == nullptr) return null_pointer("f32_column_sum", "grad");
  if (grad_bias == nullptr) return null_pointer("f32_column_sum", "grad_bias");
  // Row order, one running sum per column: the inner loop vectorises across columns.
  for (int c = 0; c < cols; ++c)
    grad_bias[c] = grad[c];
  for (int r = 1; r < rows; ++r) {
    const float* row = grad + static_cast<ptrdiff_t>(r) * cols;
    for (int c = 0; c < cols; ++c)
      grad_bias[c] += row[c];
  }
  return Status::Ok();
}

Status f32_row_max_argmax(int rows, int cols, const float* data, float* max_out,
                          int32_t* argmax_out) {
  if (rows <= 0 || cols <= 0) return bad_matrix("f32_row_max_argmax", rows, cols);
  if (data == nullptr) return null_pointer("f32_row_max_argmax", "data");
  if (max_out == nullptr) return null_pointer("f32_row_max_argmax", "max_out");
  for (int r = 0; r < rows; ++r) {
    const float* row = data + static_cast<ptrdiff_t>(r) * cols;
    float best = row[0];
    int32_t index = 0;
    for (int c = 1; c < cols; ++c) {
      // Strictly greater keeps the first maximum (ties go to the lower action).
      if (row[c] > best) {
        best = row[c];
        index = c;
      }
    }
    max_out[r] = best;
    if (argmax_out != nullptr) argmax_out[r] = index;
  }
  return Status::Ok();
}

Status f32_huber_td(int batch, int actions, const float* q, const int32_t* action,
                    const float* target, float delta, float* grad_q, float* loss_sum,
                    float* half_squared_sum) {
  if (batch <= 0 || actions <= 0) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "f32_huber_td: sizes must be positive (batch=%d actions=%d)", batch,
                         actions);
  }
  if (q == nullptr) return null_pointer("f32_huber_td", "q");
  if (action == nullptr) return null_pointer("f32_huber_td", "action");
  if (target == nullptr) return null_pointer("f32_huber_td", "target");
  if (!(delta > 0.0f)) {
    return Status::Error(StatusCode::kInvalidArgument, "f32_huber_td: delta=%g must be positive",
                         static_cast<double>(delta));
  }
  for (int b = 0; b < batch; ++b) {
    if (action[b] < 0 || action[b] >= actions) {
      return Status::Error(StatusCode::kOutOfRange, "f32_huber_td: action[%d]=%d outside [0, %d)",
                           b, static_cast<int>(action[b]), actions);
    }
  }
  // Sums in double: cheap for one batch, and the adaptive target rule compares the sum with a
  // small threshold (0.02), where float rounding of 32 terms should not decide a target copy.
  double loss = 0.0;
  double half_squared = 0.0;
  for (int b = 0; b < batch; ++b) {
    const float d = q[static_cast<ptrdiff_t>(b) * actions + action[b]] - target[b];
    const float ad = std::fabs(d);
    half_squared += 0.5 * static_cast<double>(d) * d;
    float g;
    if (ad <= delta) {
      loss += 0.5 * static_cast<double>(d) * d;
      g = d;
    } else {
      loss += static_cast<double>(delta) * (ad - 0.5 * static_cast<double>(delta));
      g = d > 0.0f ? delta : -delta;
    }
    if (grad_q != nullptr) {
      float* row = grad_q + static_cast<ptrdiff_t>(b) * actions;
      for (int a = 0; a < actions; ++a)
        row[a] = 0.0f;
      row[action[b]] = g;
    }
  }
  if (loss_sum != nullptr) *loss_sum = static_cast<float>(loss);
  if (half_squared_sum != nullptr) *half_squared_sum = static_cast<float>(half_squared);
  return Status::Ok();
}

}  // namespace rls::kernels
