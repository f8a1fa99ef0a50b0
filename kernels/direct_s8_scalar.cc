// The int8-weight direct layers of kernels/direct.h as plain loops: the only code they have (the
// table's s8_conv2d, s8w_conv2d and s8w_dense entries on every path), portable C++ that compilers
// vectorise in the dot products.
#include "kernels/direct.h"
#include "kernels/direct_conv_walk.h"
#include "kernels/direct_s8_internal.h"

namespace rls::kernels {
namespace {

// One loop for both int8-weight convolutions: In is the input type (uint8_t frame bytes or f32
// activations), Sum the accumulator (exact int32 or f32) that dot returns; the real output is
// sum * (input_scale * w_scales[oc]) + bias[oc] (input_scale 1 for f32 activations, which changes
// no bit: 1 * x == x).
template <typename In, typename Sum>
void conv_s8_weights(const Conv2dShape& s, const In* input, float input_scale,
                     const int8_t* weights, const float* w_scales, const float* bias, bool relu,
                     Sum (*dot)(const In*, const int8_t*, int), float* output) {
  auto channel = [&](const In* corner, size_t row_stride, int run, int oc) {
    const int8_t* w = weights + static_cast<size_t>(oc) * s.kernel_h * run;
    Sum sum = 0;
    for (int ky = 0; ky < s.kernel_h; ++ky)
      sum += dot(corner + ky * row_stride, w + ky * run, run);
    return static_cast<float>(sum) * (input_scale * w_scales[oc]);
  };
  internal::direct_conv_walk(s, input, bias, relu, channel, output);
}

}  // namespace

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

namespace internal {

void s8_conv2d_direct_scalar(const Conv2dShape& s, const uint8_t* input, float input_scale,
                             const int8_t* weights, const float* w_scales, const float* bias,
                             bool relu, float* output) {
  conv_s8_weights(s, input, input_scale, weights, w_scales, bias, relu, u8s8_dot, output);
}

void s8w_conv2d_direct_scalar(const Conv2dShape& s, const float* input, const int8_t* weights,
                              const float* w_scales, const float* bias, bool relu, float* output) {
  conv_s8_weights(s, input, 1.0f, weights, w_scales, bias, relu, f32s8_dot, output);
}

void s8w_dense_direct_scalar(int batch, int in, int out, const float* x, const int8_t* weights,
                             const float* w_scales, const float* bias, bool relu, float* y) {
  for (int b = 0; b < batch; ++b) {
    const float* row = x + static_cast<size_t>(b) * in;
    for (int o = 0; o < out; ++o) {
      float v = f32s8_dot(row, weights + static_cast<size_t>(o) * in, in) * w_scales[o] +
                (bias != nullptr ? bias[o] : 0.0f);
      if (relu && !(v > 0)) v = 0;
      y[static_cast<size_t>(b) * out + o] = v;
    }
  }
}

}  // namespace internal
}  // namespace rls::kernels
