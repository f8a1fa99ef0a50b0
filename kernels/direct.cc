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

// One loop for both int8-weight convolutions: In is the input type (uint8_t frame bytes or f32
// activations), Sum the accumulator (exact int32 or f32) that dot returns; the real output is
// sum * (input_scale * w_scales[oc]) + bias[oc] (input_scale 1 for f32 activations, which changes
// no bit: 1 * x == x).
template <typename In, typename Sum>
void conv_s8_weights(const Conv2dShape& s, const In* input, float input_scale,
                     const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                     Sum (*dot)(const In*, const int8_t*, int), float* output) {
  const int out_h = s.out_h();
  const int out_w = s.out_w();
  const int run = s.kernel_w * s.in_c;
  const size_t row_stride = static_cast<size_t>(s.in_w) * s.in_c;
  for (int b = 0; b < s.batch; ++b) {
    const In* image = input + static_cast<size_t>(b) * s.in_h * row_stride;
    for (int oy = 0; oy < out_h; ++oy) {
      for (int ox = 0; ox < out_w; ++ox) {
        const In* corner = image + static_cast<size_t>(oy) * s.stride * row_stride +
                           static_cast<size_t>(ox) * s.stride * s.in_c;
        float* out = output + ((static_cast<size_t>(b) * out_h + oy) * out_w + ox) * s.out_c;
        for (int oc = 0; oc < s.out_c; ++oc) {
          const int8_t* w = weights + static_cast<size_t>(oc) * s.kernel_h * run;
          Sum sum = 0;
          for (int ky = 0; ky < s.kernel_h; ++ky)
            sum += dot(corner + ky * row_stride, w + ky * run, run);
          float v = static_cast<float>(sum) * (input_scale * w_scales[oc]) +
                    (bias != nullptr ? bias[oc] : 0.0f);
          if (relu && !(v > 0)) v = 0;
          out[oc] = v;
        }
      }
    }
  }
}

}  // namespace

size_t direct_conv2d_scratch_bytes(const Conv2dShape&) {
  return 0;
}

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
  conv_s8_weights(s, input, input_scale, weights, w_scales, bias, relu, u8s8_dot, output);
  return Status::Ok();
}

int32_t u8s8_dot(const uint8_t* a, const int8_t* b, int k) {
  int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int p = 0;
  for (; p + 4 <= k; p += 4) {
    s0 += static_cast<int32_t>(a[p]) * b[p];
    s1 += static_cast<int32_t>(a[p + 1]) * b[p + 1];
    s2 += static_cast<int32_t>(a[p + 2]) * b[p + 2];
    s3 += static_cast<int32_t>(a[p + 3]) * b[p + 3];
  }
  for (; p < k; ++p)
    s0 += static_cast<int32_t>(a[p]) * b[p];
  return (s0 + s1) + (s2 + s3);
}

float f32s8_dot(const float* x, const int8_t* w, int k) {
  float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int p = 0;
  for (; p + 4 <= k; p += 4) {
    s0 += x[p] * static_cast<float>(w[p]);
    s1 += x[p + 1] * static_cast<float>(w[p + 1]);
    s2 += x[p + 2] * static_cast<float>(w[p + 2]);
    s3 += x[p + 3] * static_cast<float>(w[p + 3]);
  }
  for (; p < k; ++p)
    s0 += x[p] * static_cast<float>(w[p]);
  return (s0 + s1) + (s2 + s3);
}

Status s8w_conv2d_direct(const Conv2dShape& s, const float* input, const int8_t* weights,
                         const float* w_scales, const float* bias, bool relu, float* output) {
  RLS_RETURN_IF_ERROR(validate_direct(s, input, weights, output));
  if (w_scales == nullptr) {
    return Status::Error(StatusCode::kInvalidArgument, "s8w direct conv2d: null weight scales");
  }
  conv_s8_weights(s, input, 1.0f, weights, w_scales, bias, relu, f32s8_dot, output);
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
  for (int b = 0; b < batch; ++b) {
    const float* row = x + static_cast<size_t>(b) * in;
    for (int o = 0; o < out; ++o) {
      float v = f32s8_dot(row, weights + static_cast<size_t>(o) * in, in) * w_scales[o] +
                (bias != nullptr ? bias[o] : 0.0f);
      if (relu && !(v > 0)) v = 0;
      y[static_cast<size_t>(b) * out + o] = v;
    }
  }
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
