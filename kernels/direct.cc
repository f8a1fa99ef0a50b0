// The direct layers' argument checks and the choice of path (kernel_table.h).
#include "kernels/direct.h"

#include "kernels/kernel_table.h"

namespace rls::kernels {
namespace {

Status validate_direct(const Conv2dShape& shape, const void* input, const void* weights,
                       const void* output) {
  RLS_RETURN_IF_ERROR(conv2d_validate(shape));
  if (shape.pad != 0) {
    return Status::Error(StatusCode::kUnimplemented,
                         "direct conv2d: pad %d, only pad 0 is implemented", shape.pad);
  }
  if (input == nullptr || weights == nullptr || output == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "direct conv2d: null input/weights/output");
  }
  return Status::Ok();
}

}  // namespace

Status f32_conv2d_direct(const Conv2dShape& shape, const float* input, const float* weights,
                         const float* bias, bool relu, float* output) {
  RLS_RETURN_IF_ERROR(validate_direct(shape, input, weights, output));
  kernel_table().f32_conv2d_direct.fn(shape, input, weights, bias, relu, output);
  return Status::Ok();
}

Status f32_conv2d_direct_u8(const Conv2dShape& shape, const uint8_t* input, float input_scale,
                            const float* weights, const float* bias, bool relu, float* output) {
  RLS_RETURN_IF_ERROR(validate_direct(shape, input, weights, output));
  kernel_table().f32_conv2d_direct_u8.fn(shape, input, input_scale, weights, bias, relu, output);
  return Status::Ok();
}

Status s8_conv2d_direct(const Conv2dShape& s, const uint8_t* input, float input_scale,
                        const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                        float* output) {
  RLS_RETURN_IF_ERROR(validate_direct(s, input, weights, output));
  if (w_scales == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "s8 direct conv2d: null weight scales");
  }
  if (s.patch() > kS8DotMaxK) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "s8 direct conv2d: patch %d over %d (int32 sums could overflow)",
                         s.patch(), kS8DotMaxK);
  }
  kernel_table().s8_conv2d.fn(s, input, input_scale, weights, w_scales, bias, relu, output);
  return Status::Ok();
}

Status s8w_conv2d_direct(const Conv2dShape& s, const float* input, const int8_t* weights,
                         const float* w_scales, const float* bias, bool relu, float* output) {
  RLS_RETURN_IF_ERROR(validate_direct(s, input, weights, output));
  if (w_scales == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "s8w direct conv2d: null weight scales");
  }
  kernel_table().s8w_conv2d.fn(s, input, weights, w_scales, bias, relu, output);
  return Status::Ok();
}

Status s8w_dense_direct(int batch, int in, int out, const float* x, const int8_t* weights,
                        const float* w_scales, const float* bias, bool relu, float* y) {
  if (batch < 1 || in < 1 || out < 1 || x == nullptr || weights == nullptr || w_scales == nullptr ||
      y == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "s8w_dense_direct: batch %d, in %d, out %d (>= 1), non-null x, w, "
                         "scales, y",
                         batch, in, out);
  }
  kernel_table().s8w_dense.fn(batch, in, out, x, weights, w_scales, bias, relu, y);
  return Status::Ok();
}

Status f32_dense_direct(int batch, int in, int out, const float* x, const float* weights,
                        const float* bias, bool relu, float* y) {
  if (batch < 1 || in < 1 || out < 1 || x == nullptr || weights == nullptr || y == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "f32_dense_direct: batch %d, in %d, out %d (>= 1), non-null x, w, y",
                         batch, in, out);
  }
  kernel_table().f32_dense_direct.fn(batch, in, out, x, weights, bias, relu, y);
  return Status::Ok();
}

}  // namespace rls::kernels
