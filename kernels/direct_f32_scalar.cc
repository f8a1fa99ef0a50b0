// The scalar f32 direct layers: the reference every SIMD path is tested against, and what runs on
// the scalar path and on Cortex-M (whose firmware builds no ISA file).
#include <cstddef>

#include "kernels/direct_conv_walk.h"
#include "kernels/direct_f32_internal.h"

namespace rls::kernels::internal {
namespace {

// One template for both convolutions: In is float (an activation) or uint8_t (the frame, scaled).
template <typename In>
void conv_f32(const Conv2dShape& s, const In* input, float input_scale, const float* weights,
              const float* bias, bool relu, float* output) {
  auto channel = [&](const In* corner, size_t row_stride, int run, int oc) {
    const float* w = weights + static_cast<size_t>(oc) * s.kernel_h * run;
    float sum = 0;
    for (int ky = 0; ky < s.kernel_h; ++ky) {
      const In* x = corner + ky * row_stride;
      const float* wr = w + ky * run;
      for (int p = 0; p < run; ++p)
        sum += wr[p] * static_cast<float>(x[p]);
    }
    return sum * input_scale;
  };
  direct_conv_walk(s, input, bias, relu, channel, output);
}

}  // namespace

void f32_conv2d_direct_scalar(const Conv2dShape& s, const float* input, const float* weights,
                              const float* bias, bool relu, float* output) {
  conv_f32(s, input, 1.0f, weights, bias, relu, output);
}

void f32_conv2d_direct_u8_scalar(const Conv2dShape& s, const uint8_t* input, float input_scale,
                                 const float* weights, const float* bias, bool relu,
                                 float* output) {
  conv_f32(s, input, input_scale, weights, bias, relu, output);
}

void f32_dense_direct_scalar(int batch, int in, int out, const float* x, const float* weights,
                             const float* bias, bool relu, float* y) {
  for (int b = 0; b < batch; ++b) {
    const float* row = x + static_cast<size_t>(b) * in;
    for (int o = 0; o < out; ++o) {
      const float* w = weights + static_cast<size_t>(o) * in;
      // Four partial sums, as in the int8 dot: the compiler may vectorise without -ffast-math.
      float s0 = 0, s1 = 0, s2 = 0, s3 = 0;
      int i = 0;
      for (; i + 4 <= in; i += 4) {
        s0 += w[i] * row[i];
        s1 += w[i + 1] * row[i + 1];
        s2 += w[i + 2] * row[i + 2];
        s3 += w[i + 3] * row[i + 3];
      }
      for (; i < in; ++i)
        s0 += w[i] * row[i];
      float v = (s0 + s1) + (s2 + s3) + (bias != nullptr ? bias[o] : 0.0f);
      if (relu && !(v > 0)) v = 0;
      y[static_cast<size_t>(b) * out + o] = v;
    }
  }
}

}  // namespace rls::kernels::internal
