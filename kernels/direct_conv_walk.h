// The walk of the reference batch-1 convolutions (direct_f32_scalar.cc, direct_s8_scalar.cc):
// NHWC, no padding, every output pixel and channel in order, the bias and ReLU after the sum.
// Written once so that the f32 and the int8-weight references step through the image alike; each
// supplies only how one output channel is summed and scaled. Only the files of kernels/ include it.
#pragma once

#include <cstddef>

#include "kernels/conv2d.h"

namespace rls::kernels::internal {

// output[b][oy][ox][oc] = relu?(channel(corner, row_stride, run, oc) + bias[oc]), where corner is
// the input pixel at the top left of the output pixel's window, row_stride the input's elements
// per image row and run the elements one kernel row covers (kernel_w * in_c, contiguous in the
// input and in the weights).
template <typename In, typename Channel>
void direct_conv_walk(const Conv2dShape& s, const In* input, const float* bias, bool relu,
                      Channel channel, float* output) {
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
          float v = channel(corner, row_stride, run, oc) + (bias != nullptr ? bias[oc] : 0.0f);
          if (relu && !(v > 0)) v = 0;
          out[oc] = v;
        }
      }
    }
  }
}

}  // namespace rls::kernels::internal
