// f32 2-D convolution, NHWC activations and [out_c][kernel_h][kernel_w][in_c] weights, so that a
// convolution is one GEMM over im2col rows: [batch*out_h*out_w, kh*kw*in_c] x weights^T.
// Zero padding `pad` on every side; square stride.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/status.h"

namespace rls::kernels {

struct Conv2dShape {
  int batch = 0;
  int in_h = 0;
  int in_w = 0;
  int in_c = 0;
  int out_c = 0;
  int kernel_h = 0;
  int kernel_w = 0;
  int stride = 1;
  int pad = 0;

  int out_h() const { return (in_h + 2 * pad - kernel_h) / stride + 1; }
  int out_w() const { return (in_w + 2 * pad - kernel_w) / stride + 1; }
  int patch() const { return kernel_h * kernel_w * in_c; }  // GEMM k of the forward pass
};

Status conv2d_validate(const Conv2dShape& shape);

// A batch of uint8 images read as a float NHWC input without a float copy of it: channel c of
// image b is the plane planes[b * in_c + c] (in_h * in_w bytes, row-major), and the input element
// (b, iy, ix, c) is static_cast<float>(planes[b * in_c + c][iy * in_w + ix]) * scale, the value
// f32_from_u8_stacks writes for it. A network's first layer reads its frames this way, so the
// converted batch needs no memory of its own.
struct U8Planes {
  const uint8_t* const* planes = nullptr;
  float scale = 1.0f;
};

// output[b][oy][ox][oc] = relu?(bias[oc] + sum w[oc][ky][kx][ic] * input[b][iy][ix][ic])
size_t f32_conv2d_forward_scratch_bytes(const Conv2dShape& shape);
Status f32_conv2d_forward(const Conv2dShape& shape, const float* input, const float* weights,
                          const float* bias, bool relu, float* output, void* scratch,
                          size_t scratch_bytes);

// grad_input = d loss / d input, overwritten (not accumulated).
size_t f32_conv2d_backward_data_scratch_bytes(const Conv2dShape& shape);
Status f32_conv2d_backward_data(const Conv2dShape& shape, const float* grad_output,
                                const float* weights, float* grad_input, void* scratch,
                                size_t scratch_bytes);

// grad_weights and grad_bias (may be null) overwritten with d loss / d weights, d loss / d bias.
size_t f32_conv2d_backward_filter_scratch_bytes(const Conv2dShape& shape);
Status f32_conv2d_backward_filter(const Conv2dShape& shape, const float* input,
                                  const float* grad_output, float* grad_weights, float* grad_bias,
                                  void* scratch, size_t scratch_bytes);

// The forward and backward filter passes on a U8Planes input: the same im2col rows, the same
// floats in them and the same GEMMs in the same order as the f32 passes on the converted input,
// so the same bits. A 1x1 convolution, which the f32 passes read in place, takes im2col here.
size_t f32_conv2d_forward_u8_scratch_bytes(const Conv2dShape& shape);
Status f32_conv2d_forward_u8(const Conv2dShape& shape, const U8Planes& input, const float* weights,
                             const float* bias, bool relu, float* output, void* scratch,
                             size_t scratch_bytes);
size_t f32_conv2d_backward_filter_u8_scratch_bytes(const Conv2dShape& shape);
Status f32_conv2d_backward_filter_u8(const Conv2dShape& shape, const U8Planes& input,
                                     const float* grad_output, float* grad_weights,
                                     float* grad_bias, void* scratch, size_t scratch_bytes);

// Naive direct loops: the references for the three above.
Status f32_conv2d_forward_scalar(const Conv2dShape& shape, const float* input, const float* weights,
                                 const float* bias, bool relu, float* output);
Status f32_conv2d_backward_data_scalar(const Conv2dShape& shape, const float* grad_output,
                                       const float* weights, float* grad_input);
Status f32_conv2d_backward_filter_scalar(const Conv2dShape& shape, const float* input,
                                         const float* grad_output, float* grad_weights,
                                         float* grad_bias);

}  // namespace rls::kernels
